"""scripts/setup.sh on a machine that has never seen the development set-up (issue 25, item 1).

The main job (scripts/paper.sh) runs ``scripts/setup.sh --runtime``. Once that mode died with
status 127 and no message on a machine without clang: it probed ``clang++ --version | sed … | head
-1`` under ``set -o pipefail``. These tests run the real script, copied with the requirements files
into a scratch folder, with a PATH from which every ``clang*`` program is hidden, and with
``apt-get``, ``apt-cache`` and the venv's ``python`` replaced by stubs that record what they were
asked to do: nothing is installed. They need bash and dpkg (Debian), as the script does.
"""
from __future__ import annotations

import os
import shutil
import stat
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUNTIME_PACKAGES = {"g++", "cmake", "ninja-build", "libeigen3-dev", "python3-venv"}  # the README's list
DEV_ONLY_PACKAGES = {"catch2", "make", "git", "clang"}  # clang-tidy comes from PyPI (requirements-dev.txt)

pytestmark = pytest.mark.skipif(shutil.which("bash") is None or shutil.which("dpkg") is None,
                                reason="scripts/setup.sh is for Debian: needs bash and dpkg")


def _stub(path: Path, body: str) -> None:
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)


def _tree(tmp_path: Path, *, dpkg_says_missing: bool, apt_rc: int = 0) -> tuple[Path, dict]:
    """A copy of the script's folder, a PATH without clang, and the stubs' log files."""
    work = tmp_path / "repo"
    (work / "scripts").mkdir(parents=True)
    shutil.copy(ROOT / "scripts" / "setup.sh", work / "scripts" / "setup.sh")
    for req in ("requirements.txt", "requirements-dev.txt"):
        shutil.copy(ROOT / req, work / req)
    logs = {name: tmp_path / f"{name}.log" for name in ("apt-get", "apt-cache", "python", "dpkg")}
    # The venv's python: records its arguments (the script calls it for pip only), installs nothing.
    (work / ".venv" / "bin").mkdir(parents=True)
    _stub(work / ".venv" / "bin" / "python", f'echo "$*" >> "{logs["python"]}"\n')
    # PATH: a folder of links to every program on the real PATH except clang, clang++, clang-tidy
    # (and any clang-N), with the stubs in front of it.
    stubs = tmp_path / "stubs"
    farm = tmp_path / "farm"
    stubs.mkdir()
    farm.mkdir()
    _stub(stubs / "apt-get", f'echo "$*" >> "{logs["apt-get"]}"\nexit {apt_rc}\n')
    _stub(stubs / "apt-cache", f'echo "$*" >> "{logs["apt-cache"]}"\nexit 1\n')
    if dpkg_says_missing:  # every package reported as not installed: the script must ask for them
        _stub(stubs / "dpkg", f'echo "$*" >> "{logs["dpkg"]}"\nexit 1\n')
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if not d or not os.path.isdir(d):
            continue
        for entry in os.scandir(d):
            if entry.name.startswith("clang") or (farm / entry.name).exists():
                continue
            if entry.is_file() and os.access(entry.path, os.X_OK):
                (farm / entry.name).symlink_to(entry.path)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHON", "VIRTUAL_ENV")}
    env["PATH"] = f"{stubs}{os.pathsep}{farm}"
    return work, {"env": env, "logs": logs, "farm": farm}


def _run(work: Path, env: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(work / "scripts" / "setup.sh"), *args], cwd=work, env=env,
                          capture_output=True, text=True, timeout=120)


def _requested(log: Path) -> set:
    """The packages of every `apt-get install` call the stub recorded."""
    pkgs = set()
    for line in log.read_text().splitlines() if log.exists() else []:
        words = line.split()
        if "install" in words:
            pkgs |= {w for w in words[words.index("install") + 1:] if not w.startswith("-")}
    return pkgs


def test_runtime_setup_without_clang_succeeds(tmp_path):
    # The machine's own dpkg answers; clang hidden. The bug: exit 127 at the clang probe.
    work, ctx = _tree(tmp_path, dpkg_says_missing=False)
    assert not any(p.name.startswith("clang") for p in ctx["farm"].iterdir())
    res = _run(work, ctx["env"], "--runtime")
    assert res.returncode == 0, res.stderr
    assert "FAILED" not in res.stderr
    # Whatever it found missing, it asked for runtime packages only, and pip got requirements.txt.
    assert _requested(ctx["logs"]["apt-get"]) <= RUNTIME_PACKAGES
    assert ctx["logs"]["python"].read_text().split("\n")[-2].endswith("-r requirements.txt")


def test_runtime_setup_requests_only_runtime_packages(tmp_path):
    # dpkg stubbed to say nothing is installed: the script must ask apt-get for exactly the runtime
    # set (and never for clang's libFuzzer runtime, which needs apt-cache), and exit 0.
    work, ctx = _tree(tmp_path, dpkg_says_missing=True)
    res = _run(work, ctx["env"], "--runtime")
    assert res.returncode == 0, res.stderr
    assert _requested(ctx["logs"]["apt-get"]) == RUNTIME_PACKAGES
    assert not ctx["logs"]["apt-cache"].exists()
    assert not (_requested(ctx["logs"]["apt-get"]) & DEV_ONLY_PACKAGES)


def test_dev_setup_without_clang_asks_for_it(tmp_path):
    # The development mode on the same bare machine asks for the runtime and the dev packages and
    # does not die on the clang probe (clang is still absent: the stub installs nothing).
    work, ctx = _tree(tmp_path, dpkg_says_missing=True)
    res = _run(work, ctx["env"])
    assert res.returncode == 0, res.stderr
    assert _requested(ctx["logs"]["apt-get"]) == RUNTIME_PACKAGES | DEV_ONLY_PACKAGES
    assert ctx["logs"]["python"].read_text().split("\n")[-2].endswith("-r requirements-dev.txt")


def test_failed_install_prints_one_line_naming_it(tmp_path):
    work, ctx = _tree(tmp_path, dpkg_says_missing=True, apt_rc=100)
    res = _run(work, ctx["env"], "--runtime")
    assert res.returncode != 0
    failed = [line for line in res.stderr.splitlines() if line.startswith("setup: FAILED:")]
    assert len(failed) == 1, res.stderr
    # It names the step (the update is the first apt-get call) and says what to do.
    assert "apt-get update" in failed[0] and "—" in failed[0]
    assert not ctx["logs"]["python"].exists()  # nothing after the failure ran


def test_failed_install_step_names_the_packages(tmp_path):
    # apt-get update succeeds, install fails: the one line names the packages to install by hand.
    work, ctx = _tree(tmp_path, dpkg_says_missing=True)
    _stub(Path(ctx["env"]["PATH"].split(os.pathsep)[0]) / "apt-get",
          f'echo "$*" >> "{ctx["logs"]["apt-get"]}"\n[ "$1" = update ] && exit 0\nexit 100\n')
    res = _run(work, ctx["env"], "--runtime")
    assert res.returncode != 0
    failed = [line for line in res.stderr.splitlines() if line.startswith("setup: FAILED:")]
    assert len(failed) == 1, res.stderr
    assert all(p in failed[0] for p in RUNTIME_PACKAGES)
    assert "apt-get install" in failed[0]


def test_unknown_argument_is_one_line(tmp_path):
    work, ctx = _tree(tmp_path, dpkg_says_missing=False)
    res = _run(work, ctx["env"], "--runtim")
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "setup: FAILED: unknown argument '--runtim' — use scripts/setup.sh [--runtime]"]
