"""tests/python/conftest.py fails the session on a skip outside its allowlist, and counts every skip.

Runs pytest once in a subprocess on a throw-away folder holding a copy of that conftest and two
synthetic test files: a skip for a missing optional dependency (in a test and at module level)
makes the session exit 1 although no test failed, and is printed as unexpected; the lane-path skip
beside them is counted as allowed. (The exit 0 of an all-allowed session is what every run of this
suite on a CPU without AVX-512 shows.)"""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _run(tmp_path: Path, body: str, module_level: str | None = None) -> subprocess.CompletedProcess:
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_synthetic.py").write_text("import pytest\n\n" + body)
    if module_level is not None:  # a second file that skips at collection
        (tmp_path / "test_module_level.py").write_text(module_level)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--rootdir", str(tmp_path),
                           str(tmp_path)], cwd=tmp_path, capture_output=True, text=True, timeout=120)


def test_unexpected_skip_fails_the_session(tmp_path):
    # A module-level importorskip (how a missing mpmath or hypothesis skipped silently) and a
    # skip inside a test: both unexpected, so the session fails although nothing "failed".
    r = _run(tmp_path, "def test_ok():\n    pass\n\n"
                       "def test_missing():\n    pytest.importorskip('no_such_module_for_the_skip_policy')\n\n"
                       "def test_lane():\n    pytest.skip('lane ISA path avx512: not supported by this CPU')\n",
             module_level="import pytest\nmp = pytest.importorskip('no_such_mpmath')\n\ndef test_x():\n    pass\n")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "skips: 3 (1 allowed, 2 unexpected)" in r.stdout, r.stdout
    assert "UNEXPECTED test_module_level.py: could not import 'no_such_mpmath'" in r.stdout, r.stdout
    assert "UNEXPECTED test_synthetic.py::test_missing: could not import 'no_such_module_for_the_skip_policy'" \
        in r.stdout, r.stdout
    assert "allowed    test_synthetic.py::test_lane: lane ISA path avx512" in r.stdout, r.stdout
    assert "1 passed, 3 skipped" in r.stdout, r.stdout
