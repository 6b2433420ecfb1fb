#!/usr/bin/env bash
# scripts/test.sh — set up and run every test: the README's test command, also run by CI.
#   1. Release build with -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror; ctest
#      (Catch2 unit tests, the no-heap proof, the find_package consumer, the flight profile,
#      clang-tidy, the fuzz corpus). The Python module is left to stage 3, which builds it.
#   2. The C++ tests again under AddressSanitizer + UBSan, compiled by clang (so the unit tests
#      run built by both compilers; clang compiles this build in 0.45 of GCC's CPU).
#   3. pip install . into .venv (the user's packaging path) and pytest against the installed module.
#   4. Short libFuzzer run of every harness (scripts/fuzz.sh: 10⁴ executions each, clang).
# Heavier statistical studies are opt-in: scripts/test.sh --slow (adds pytest -m slow and
# Catch2 [.slow] cases).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SLOW=0
[ "${1:-}" = "--slow" ] && SLOW=1
# Each stage's wall and CPU time (user + sys of every process it ran, from bash's `times`),
# printed as it ends and again as one table at the end (issue 25 item 4: where CI's CPU goes).
summary=()
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
children_cpu() {  # user + sys seconds of this shell's finished children, from the last `times`
  tail -1 "$times_file" | awk '{ n = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); n += a[1] * 60 + a[2] } print n }'
}
stage() {  # stage NAME COMMAND... — run, time and record one stage
  local name=$1; shift
  local t0 c0 line
  times > "$times_file"  # the builtin, in this shell: a $(…) subshell would see no children
  c0=$(children_cpu); t0=$(date +%s.%N)
  "$@"
  times > "$times_file"
  line=$(awk -v n="$name" -v t0="$t0" -v t1="$(date +%s.%N)" -v c0="$c0" -v c1="$(children_cpu)" \
    'BEGIN { printf "%-30s wall %7.1f s   CPU %7.1f s = %5.1f min", n, t1 - t0, c1 - c0, (c1 - c0) / 60 }')
  echo "time: $line"
  summary+=("$line")
}
stage "0 setup" bash scripts/setup.sh
PY=$PWD/.venv/bin/python
JOBS=${JOBS:-$(nproc)}

# The release build leaves the Python module to stage 3 (pip builds it there for the tests that
# use it; building it here too cost ≈ 5.5 CPU-min), the in-tree C++ example to ctest's
# install:consumer, which builds and runs the same file against the installed package, and the
# benchmarks (never run here) to ctest's bench:compiles:* (clang -fsyntax-only with our warnings:
# 0.5 CPU-min against 2 for building them). Python is still given, for cmake:missing_pybind11_is_named.
release_build() {
  cmake -S . -B build/ci-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DSINS_BUILD_PYTHON=OFF \
    -DSINS_BUILD_BENCHMARKS=OFF -DSINS_BUILD_EXAMPLES=OFF -DSINS_UNITY_TESTS=ON -DPython_EXECUTABLE="$PY" -DSINS_WERROR=ON >/dev/null
  cmake --build build/ci-release -j"$JOBS"
}
release_ctest() {
  ctest --test-dir build/ci-release --output-on-failure -j"$JOBS"
  if [ "$SLOW" = 1 ]; then
    build/ci-release/tests/sins_tests "[.slow]"
  fi
}
# The sanitizer build is clang's (the -fsanitize runtime the fuzz stage uses too): the same unit
# tests under ASan + UBSan at -O1, compiled in 4.3 CPU-min against GCC's 9.5 (2-core AMD EPYC).
asan_build() {
  command -v clang++ >/dev/null 2>&1 || { echo "test.sh: clang++ not found — run scripts/setup.sh (apt-get install clang)" >&2; return 1; }
  cmake -S . -B build/ci-asan -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DSINS_SANITIZE=ON -DSINS_BUILD_PYTHON=OFF \
    -DSINS_BUILD_BENCHMARKS=OFF -DSINS_BUILD_EXAMPLES=OFF -DSINS_UNITY_TESTS=ON >/dev/null
  cmake --build build/ci-asan -j"$JOBS"
}
asan_ctest() {
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/ci-asan --output-on-failure -j"$JOBS"
}
pytest_installed() {
  local marker=(-m "not slow")
  [ "$SLOW" = 1 ] && marker=(-m "")
  # pytest-xdist: one worker per core, each taking whole test files (--dist loadfile), so a
  # module-scoped fixture is computed once, as in a serial run.
  (cd /tmp && MPLBACKEND=Agg "$PY" -m pytest -q -p no:cacheprovider -n "$JOBS" --dist loadfile "${marker[@]}" "$OLDPWD/tests/python")
}

echo "== 1/4 Release build + ctest"
stage "1a release build" release_build
stage "1b release ctest" release_ctest

echo "== 2/4 AddressSanitizer + UBSan build of the C++ tests"
stage "2a asan build" asan_build
stage "2b asan ctest" asan_ctest

echo "== 3/4 pip install . and pytest against the installed package"
stage "3a pip install ." "$PY" -m pip install -q .
stage "3b pytest" pytest_installed

echo "== 4/4 libFuzzer: short run of every harness (scripts/fuzz.sh --long for 10⁶ each)"
stage "4 fuzz" bash scripts/fuzz.sh

echo "== stage times (wall, and CPU = user + sys of all processes)"
printf '%s\n' "${summary[@]}"
