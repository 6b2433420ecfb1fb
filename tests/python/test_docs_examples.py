"""Every code block of README.md and docs/*.md runs as written.

Blocks are fenced with a language: ``python`` blocks are executed, ``bash`` blocks are run with
bash (``python`` on the PATH is this interpreter), ``cmake`` blocks are fragments of a consumer's
CMakeLists that the ctest case ``install:recipe`` builds, ``text`` blocks are diagrams and usage
synopses (not code). A block that must not run here is preceded by an HTML comment
``<!-- not run in tests: <reason> -->`` (or ``<!-- install-recipe: ... -->``, run by ctest); the
list of such blocks is pinned below so that it stays small and each entry keeps its reason.
Each block runs in a fresh empty folder.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```([A-Za-z0-9_+-]*)\s*$")
SKIP = re.compile(r"^<!--\s*(not run in tests|install-recipe):\s*(.+?)\s*-->$")
LANGUAGES = {"python", "bash", "cmake", "text"}

#: (file, first line of the block) of every block not run here, with the reason in the file.
EXPECTED_SKIPS = {
    ("README.md", "bash scripts/paper.sh    # set up, install sins, reproduce the paper into out/paper (main job)"),
    ("README.md", "cmake -S . -B build -DSINS_BUILD_TESTS=OFF"),
    ("README.md", "pip install .            # scikit-build-core + pybind11; Eigen from the system or PyPI cmeel-eigen"),
    ("README.md", "python -m sins paper --out out/paper --runs 30 --seed 1 --threads 0 --dt 0.005   # the defaults; or: sins paper"),
    ("paper_reproduction.md", "python -m sins paper --out out/paper          # or: sins paper --out out/paper; or bash scripts/paper.sh"),
    ("README.md", "python -m sins study examples/studies/trade.toml --out out/trade"),
    ("studies.md", "python -m sins study examples/studies/trade.toml            # paper sensors vs tactical MEMS -> out/trade"),
}


def code_blocks(path: Path) -> list[dict]:
    """The fenced blocks of a Markdown file: language, code, line, and the skip reason if any."""
    lines = path.read_text(encoding="utf-8").splitlines()
    blocks, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            prev = next((lines[k].strip() for k in range(i - 1, -1, -1) if lines[k].strip()), "")
            skip = SKIP.match(prev)
            blocks.append({"file": path.name, "line": i + 1, "lang": m.group(1), "code": "\n".join(lines[i + 1:j]),
                           "skip": skip.group(2) if skip else None})
            i = j + 1
        else:
            i += 1
    return blocks


ALL = [b for p in DOCS for b in code_blocks(p)]
RUN = [b for b in ALL if b["skip"] is None and b["lang"] in ("python", "bash")]


def test_every_block_says_its_language_and_the_skips_are_the_pinned_few():
    assert ALL, "no code blocks found"
    untagged = [(b["file"], b["line"]) for b in ALL if b["lang"] not in LANGUAGES]
    assert not untagged, f"blocks without a language in {sorted(LANGUAGES)}: {untagged}"
    skipped = {(b["file"], b["code"].splitlines()[0]) for b in ALL if b["skip"] is not None}
    assert skipped == EXPECTED_SKIPS
    assert all(len(b["skip"]) > 20 for b in ALL if b["skip"] is not None)  # each says why
    assert [b["file"] for b in ALL if b["lang"] == "cmake"] == ["README.md"]  # the one ctest builds


@pytest.mark.parametrize("block", RUN, ids=[f"{b['file']}:{b['line']}" for b in RUN])
def test_block_runs_as_written(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if block["lang"] == "python":
        os.environ.setdefault("MPLBACKEND", "Agg")
        exec(compile(block["code"], f"{block['file']}:{block['line']}", "exec"), {"__name__": "__doc_example__"})
        return
    bindir = tmp_path / ".bin"
    bindir.mkdir()
    wrapper = bindir / "python"  # a wrapper, not a symlink: a venv's interpreter finds its packages by its path
    wrapper.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
    wrapper.chmod(0o755)
    env = {**os.environ, "PATH": f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}", "MPLBACKEND": "Agg"}
    r = subprocess.run(["bash", "-euo", "pipefail", "-c", block["code"]], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{block['file']}:{block['line']} failed:\n{r.stdout}\n{r.stderr}"
