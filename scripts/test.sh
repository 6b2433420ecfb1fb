#!/usr/bin/env bash
# scripts/test.sh — set up and run every test: the README's test command, also run by CI.
#   1. Release build with -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror; ctest
#      (Catch2 unit tests, the no-heap proof, the find_package consumer; not the in-tree pytest,
#      which stage 3 runs against the installed package).
#   2. The C++ tests again under AddressSanitizer + UBSan.
#   3. pip install . into .venv (the user's packaging path) and pytest against the installed module.
#   4. Short libFuzzer run of every harness (scripts/fuzz.sh: 10⁴ executions each, clang).
# Heavier statistical studies are opt-in: scripts/test.sh --slow (adds pytest -m slow and
# Catch2 [.slow] cases).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SLOW=0
[ "${1:-}" = "--slow" ] && SLOW=1
bash scripts/setup.sh
PY=$PWD/.venv/bin/python
JOBS=${JOBS:-$(nproc)}

echo "== 1/4 Release build + ctest"
cmake -S . -B build/ci-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DSINS_BUILD_PYTHON=ON \
  -DPython_EXECUTABLE="$PY" -DSINS_WERROR=ON >/dev/null
cmake --build build/ci-release -j"$JOBS"
ctest --test-dir build/ci-release --output-on-failure -j"$JOBS" -E '^python:pytest$'
if [ "$SLOW" = 1 ]; then
  build/ci-release/tests/sins_tests "[.slow]"
fi

echo "== 2/4 AddressSanitizer + UBSan build of the C++ tests"
cmake -S . -B build/ci-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSINS_SANITIZE=ON -DSINS_BUILD_PYTHON=OFF \
  -DSINS_BUILD_BENCHMARKS=OFF -DSINS_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build/ci-asan -j"$JOBS"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/ci-asan --output-on-failure -j"$JOBS"

echo "== 3/4 pip install . and pytest against the installed package"
"$PY" -m pip install -q .
marker=(-m "not slow")
[ "$SLOW" = 1 ] && marker=(-m "")
(cd /tmp && MPLBACKEND=Agg "$PY" -m pytest -q -p no:cacheprovider "${marker[@]}" "$OLDPWD/tests/python")

echo "== 4/4 libFuzzer: short run of every harness (scripts/fuzz.sh --long for 10⁶ each)"
bash scripts/fuzz.sh
