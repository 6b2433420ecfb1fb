"""Every code block of README.md and docs/*.md runs as written.

Blocks are fenced with a language: ``python`` blocks are executed, ``bash`` blocks are run with
bash (``python`` on the PATH is this interpreter), ``cmake`` blocks are fragments of a consumer's
CMakeLists that the ctest case ``install:recipe`` builds, ``text`` blocks are diagrams and usage
synopses (not code). A block that must not run here is preceded by an HTML comment
``<!-- not run in tests: <reason> -->`` (or ``<!-- install-recipe: ... -->``, run by ctest); the
list of such blocks is pinned below so that it stays small and each entry keeps its reason.
Each block runs in a fresh empty folder.

Expected outputs written as comments in a ``python`` block are compared, not only run: every
top-level ``print(...)`` or bare expression of a run block that carries a trailing comment (the
comment says what it prints, or gives its shape) must have an entry in ``EXPECTED_OUTPUTS``, a
check of what that line printed and of the block's namespace with the tolerance the comment's
wording stands for (entries may also check other commented lines, e.g. a call's effect); an entry
whose line is gone fails too.
"""
from __future__ import annotations

import ast
import io
import os
import re
import tokenize
import subprocess
import sys
from pathlib import Path

import numpy as np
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


# ---- expected outputs in comments --------------------------------------------------------------

def _close(x, ref, atol):
    return bool(np.all(np.abs(np.asarray(x, dtype=float) - np.asarray(ref, dtype=float)) <= atol))


def _check_ideal_mode(printed, ns):
    # "ideal mode: about a millimetre [m]": within a factor of 2 of 1 mm (measured 1.085e-3 m).
    (v,), = printed
    return 0.5e-3 <= float(v) <= 2e-3, f"max |δR| = {v} m"


def _check_alignment(printed, ns):
    # "levelled, gyrocompassed: 0 0 90" [deg], at the digits written (whole degrees; measured
    # 1.1e-6, 2e-22, 90 − 1e-14).
    (roll, pitch, yaw), = printed
    return [round(float(roll)), round(float(pitch)), round(float(yaw))] == [0, 0, 90], (roll, pitch, yaw)


def _check_still(printed, ns):
    # "still at 52°, 30 m, at rest" after 60 s: 52° to the digits written, 30 m to the metre, at
    # rest to 1 mm/s per NED axis (measured: 3e-9°, 4e-7 m, 1.1e-5 m/s).
    (lat, h, v), = printed
    ok = round(float(lat)) == 52 and abs(float(h) - 30.0) < 0.5 and _close(v, [0, 0, 0], 1e-3)
    return ok, (lat, h, v)


def _check_poses_truth(printed, ns):
    # "4001 [ 0.  1.998 -9.806]: 2 m/s² into the turn, g up": the printed values exactly (the
    # round(3) is in the code), and the closed form v²/r = 20²/200 = 2 m/s² to the 2 % of
    # gravity's change over 100 m and the ellipsoid's radii used by the block.
    (n, f), = printed
    ok = n == 4001 and np.array_equal(np.asarray(f), [0.0, 1.998, -9.806])
    return ok and abs(float(f[1]) - 2.0) < 0.04, (n, f)


def _check_replay_exact(printed, ns):
    # "~1e-6 m: the log is exact": the height error after the replay is of order 1e-6 m, i.e. within
    # half a decade of it (3.2e-7 … 3.2e-6 m; measured 1.42e-6 m).
    (dh,), = printed
    return 10 ** -6.5 <= abs(float(dh)) <= 10 ** -5.5, f"height error {dh} m"


def _shapes(ns, names, shape):
    return all(np.shape(ns["tr"][k]) == shape for k in names)


#: (file, line of a run block, stripped) -> check(printed, namespace) -> (ok, what to show).
#: ``printed`` is the list of the argument tuples that line's print calls received.
EXPECTED_OUTPUTS = {
    ("README.md", 'truth = sins.launch_vehicle_trajectory(dt=0.005)    # the default scenario: 500 s, 100 001 samples'):
        lambda p, ns: (ns["truth"]["t"].size == 100_001 and ns["truth"]["t"][-1] == 500.0, ns["truth"]["t"][-1]),
    ("README.md", 'out["R_B"]   # (M, 3), M = 100 000 / 2 + 1: one row per 2-sample update'):
        lambda p, ns: (ns["out"]["R_B"].shape == (50_001, 3), ns["out"]["R_B"].shape),
    ("README.md", 'print(np.max(np.abs(out["R_B"] - truth["R_B"][::2])))   # ideal mode: about a millimetre [m]'):
        _check_ideal_mode,
    ("README.md", 'print(a["roll_deg"], a["pitch_deg"], a["yaw_deg"])                           '
                  '# levelled, gyrocompassed: 0 0 90'): _check_alignment,
    ("README.md", 'print(r["lat_deg"][-1], r["height_m"][-1], r["v_ned"][-1])                   '
                  '# still at 52°, 30 m, at rest'): _check_still,
    ("README.md", 'print(tr["t"].size, tr["f_S"][0].round(3))            '
                  '# 4001 [ 0.  1.998 -9.806]: 2 m/s² into the turn, g up'): _check_poses_truth,
    ("README.md", 'print(r["height_m"][-1] - sins.replay_initial_state(tr, k=-1)["height_m"])   '
                  '# ~1e-6 m: the log is exact'): _check_replay_exact,
    ("covariance.md", 'cov.sigma_R_B            # (n_out, 3) [m]; also sigma_V_B [m/s], sigma_phi_B [rad], mean_*, rms_*'):
        lambda p, ns: (all(getattr(ns["cov"], f"{k}_{q}").shape == (501, 3) for k in ("sigma", "mean", "rms")
                           for q in ("R_B", "V_B", "phi_B")), ns["cov"].sigma_R_B.shape),
    ("covariance.md", 'b.table(500.0)           # rows per term + RSS: R_axis_m, R_3d_m, …, theta_3d_deg, *_share_pct'):
        lambda p, ns: ([r["term"] for r in ns["b"].table(500.0)] == [*ns["b"].contributions, "RSS"]
                       and {"R_axis_m", "R_3d_m", "theta_3d_deg", "R_share_pct", "V_share_pct", "theta_share_pct"}
                       <= set(ns["b"].table(500.0)[0]), ns["b"].table(500.0)[0].keys()),
    ("covariance.md", 'b.contributions["accel.bias"].sigma_V   # pooled per-axis σ(t)'):
        lambda p, ns: (np.allclose(ns["b"].contributions["accel.bias"].sigma_V,
                                   np.sqrt(np.mean(ns["b"].contributions["accel.bias"].sigma_V_B ** 2, axis=1)),
                                   rtol=1e-12, atol=0), "sigma_V vs √(mean of sigma_V_B² over the axes)"),
    ("launch_vehicle.md", 'tr["t"], tr["R_B"], tr["V_B"], tr["q_B_S"]      # (n,), (n, 3), (n, 3), (n, 4) w, x, y, z'):
        lambda p, ns: (_shapes(ns, ["t"], (ns["tr"]["t"].size,)) and _shapes(ns, ["R_B", "V_B"], (ns["tr"]["t"].size, 3))
                       and _shapes(ns, ["q_B_S"], (ns["tr"]["t"].size, 4))
                       and np.allclose(np.linalg.norm(ns["tr"]["q_B_S"], axis=1), 1.0, atol=1e-12), "shapes"),
    ("launch_vehicle.md", 'tr["omega_S"], tr["f_S"], tr["euler"]            # (n, 3): rad/s, m/s², (pitch, yaw, roll) rad'):
        lambda p, ns: (_shapes(ns, ["omega_S", "f_S", "euler"], (ns["tr"]["t"].size, 3)), "shapes"),
    ("launch_vehicle.md", 'tr["dtheta_S"], tr["dv_S"]                       # (n − 1, 3) exact increments'):
        lambda p, ns: (_shapes(ns, ["dtheta_S", "dv_S"], (ns["tr"]["t"].size - 1, 3)), "shapes"),
    ("launch_vehicle.md", 'tr["solution"]                                   # solved parameters, cutoff orbit, figures'):
        lambda p, ns: (isinstance(ns["tr"]["solution"], dict) and "orbit_inclination_deg" in ns["tr"]["solution"],
                       sorted(ns["tr"]["solution"])[:5]),
    ("launch_vehicle.md", 'sins.LaunchVehicleParams.fields()                # every field with its unit'):
        lambda p, ns: (len(ns["sins"].LaunchVehicleParams.fields()) > 10, ns["sins"].LaunchVehicleParams.fields()),
    ("launch_vehicle.md", 'sins.trajectory.plot_trajectory(tr, "traj.png")  # altitude, speed, angles, f_S, ω_S vs time'):
        lambda p, ns: (Path("traj.png").stat().st_size > 10_000, Path("traj.png").stat().st_size),
    ("calibration.md", 'print(len(back), back.duration)   # prints 6 360.0'):
        lambda p, ns: (p == [(6, 360.0)], p),
}


def _shows_a_value(node: ast.expr) -> bool:
    """A print(...) call, or a bare value (a name, attribute, subscript, tuple: what a REPL shows);
    not a call made for its effect, whose comment describes the call."""
    if isinstance(node, ast.Call):
        return isinstance(node.func, ast.Name) and node.func.id == "print"
    return True


def _commented_expressions(code: str) -> dict[int, str]:
    """Line (1-based in the block) -> stripped text of each top-level expression statement that
    shows a value and carries a trailing comment: the lines whose comment states an output."""
    comments = {tok.start[0] for tok in tokenize.generate_tokens(io.StringIO(code).readline)
                if tok.type == tokenize.COMMENT}
    lines = code.splitlines()
    return {st.lineno: lines[st.lineno - 1].strip() for st in ast.parse(code).body
            if isinstance(st, ast.Expr) and _shows_a_value(st.value) and st.end_lineno in comments}


def test_every_commented_output_has_a_check():
    required = {(b["file"], text) for b in RUN if b["lang"] == "python"
                for text in _commented_expressions(b["code"]).values()}
    every_line = {(b["file"], line.strip()) for b in RUN if b["lang"] == "python" for line in b["code"].splitlines()}
    assert required - set(EXPECTED_OUTPUTS) == set(), "comments stating an output, not compared"
    assert set(EXPECTED_OUTPUTS) - every_line == set(), "checks whose line is no longer in a run block"


@pytest.mark.parametrize("block", RUN, ids=[f"{b['file']}:{b['line']}" for b in RUN])
def test_block_runs_as_written(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if block["lang"] == "python":
        os.environ.setdefault("MPLBACKEND", "Agg")
        name = f"{block['file']}:{block['line']}"
        lines = block["code"].splitlines()
        printed: dict[int, list[tuple]] = {}

        def recording_print(*args, **kwargs):  # what each line printed, by its line in the block
            frame = sys._getframe(1)
            if frame.f_code.co_filename == name:
                printed.setdefault(frame.f_lineno, []).append(args)
            print(*args, **kwargs)

        ns = {"__name__": "__doc_example__", "print": recording_print}
        exec(compile(block["code"], name, "exec"), ns)
        for k, line in enumerate(lines, start=1):
            check = EXPECTED_OUTPUTS.get((block["file"], line.strip()))
            if check is not None:
                ok, shown = check(printed.get(k, []), ns)
                assert ok, f"{name}+{k - 1}: {line.strip()!r}: got {shown}"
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
