"""Session policy for tests/python: no silent skips.

The optional test dependencies (mpmath, hypothesis, python-ins, dask.distributed, SciPy) are in
requirements-dev.txt, so a test that skips because one is missing hides a check that CI is meant
to run. At the end of the session this file prints the number of skipped tests and collection
units, and fails the session (exit status 1) on any skip whose reason does not match
``ALLOWED_SKIPS``. The one allowed reason is a Monte Carlo lane path the CPU lacks
(tests/python/test_montecarlo.py: ``lane ISA path avx512: not supported by this CPU``): the
machine cannot run it, and the skip names the path, so the output says which paths were not
verified. tests/python/test_skip_policy.py runs this file on synthetic skips, both ways.
"""
from __future__ import annotations

import re

import pytest

#: Reasons (regular expressions, matched at the start of the skip message) a test may skip for.
ALLOWED_SKIPS = (re.compile(r"lane ISA path (avx2|avx512): not supported by this CPU"),)

_skips: list[tuple[str, str, bool]] = []  # (node id, reason, allowed)


def _reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:  # (path, line, "Skipped: reason")
        text = str(longrepr[2])
    else:
        text = str(longrepr)
    return text[len("Skipped: "):] if text.startswith("Skipped: ") else text


def _record(report) -> None:
    if getattr(report, "wasxfail", None) is not None:  # an expected failure, not a skip
        return
    reason = _reason(report)
    _skips.append((report.nodeid, reason, any(p.match(reason) for p in ALLOWED_SKIPS)))


def _controller(config) -> bool:
    return not hasattr(config, "workerinput")  # under pytest-xdist, only the controller decides


def pytest_runtest_logreport(report):
    if report.skipped and report.when in ("setup", "call"):
        _record(report)


def pytest_collectreport(report):
    if report.skipped:  # e.g. a module-level pytest.importorskip
        _record(report)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not _controller(config):
        return
    bad = [(n, r) for n, r, ok in _skips if not ok]
    terminalreporter.write_sep("-", f"skips: {len(_skips)} ({len(_skips) - len(bad)} allowed, {len(bad)} unexpected)")
    for nodeid, reason, ok in _skips:
        terminalreporter.write_line(f"{'allowed   ' if ok else 'UNEXPECTED'} {nodeid}: {reason}")
    if bad:
        terminalreporter.write_line("unexpected skips fail the session: install requirements-dev.txt, or fix the test "
                                    "(allowed reasons: tests/python/conftest.py ALLOWED_SKIPS)")


@pytest.hookimpl(trylast=True)
def pytest_sessionfinish(session, exitstatus):
    if _controller(session.config) and any(not ok for _n, _r, ok in _skips) and exitstatus == 0:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
