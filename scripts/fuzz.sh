#!/usr/bin/env bash
# scripts/fuzz.sh — build the libFuzzer harnesses of tests/fuzz/ with clang
# (-fsanitize=fuzzer,address,undefined) and fuzz each one (docs/fuzzing.md).
#   scripts/fuzz.sh            short run: 10⁴ executions per harness (CI, from scripts/test.sh)
#   scripts/fuzz.sh --long     10⁶ executions per harness
#   RUNS=N scripts/fuzz.sh     N executions per harness
#   SEED=S                     libFuzzer's seed: fixed (1) for the short run so that CI is
#                              reproducible, random (0) for --long unless given
# Each harness starts from its regression corpus tests/fuzz/corpus/<harness>/ (read-only: new
# inputs go to build/fuzz/runs/<harness>/). A crash, sanitizer report or invariant violation stops
# the script non-zero and leaves the input in build/fuzz/crash-*: minimise it
# (build/fuzz/fuzz_<harness> -minimize_crash=1 <file>), fix the bug, and add the input to
# tests/fuzz/corpus/<harness>/ so that ctest (fuzz:regression:*) replays it for ever.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUNS=${RUNS:-10000}
SEED=${SEED:-1}
if [ "${1:-}" = "--long" ]; then RUNS=1000000; SEED=${SEED_LONG:-0}; fi
CXX=${FUZZ_CXX:-$(command -v clang++ || true)}
if [ -z "$CXX" ]; then echo "fuzz.sh: clang++ not found (scripts/setup.sh installs it)" >&2; exit 1; fi
EIGEN=${EIGEN_INCLUDE:-/usr/include/eigen3}
OUT=build/fuzz
mkdir -p "$OUT"
HARNESSES=(step_increment step_rates sensor_model term_mask validate)
flags=(-std=c++17 -O1 -g1 -Wall -Wextra -Werror -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Iinclude -isystem "$EIGEN")
pids=()
for h in "${HARNESSES[@]}"; do
  "$CXX" "${flags[@]}" "tests/fuzz/fuzz_$h.cpp" -o "$OUT/fuzz_$h" & pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
for h in "${HARNESSES[@]}"; do
  mkdir -p "$OUT/runs/$h"
  start=$(date +%s)
  "$OUT/fuzz_$h" -runs="$RUNS" -seed="$SEED" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$OUT/" "$OUT/runs/$h" "tests/fuzz/corpus/$h" >"$OUT/$h.log" 2>&1 || {
    tail -40 "$OUT/$h.log" >&2
    echo "fuzz.sh: harness $h FAILED (input in $OUT/crash-*)" >&2
    exit 1
  }
  execs=$(grep -m1 'stat::number_of_executed_units' "$OUT/$h.log" | awk '{print $2}')
  cov=$(grep -E '^#[0-9]+.*DONE' "$OUT/$h.log" | grep -o 'cov: [0-9]*' | tail -1)
  echo "fuzz: $h: $execs executions, $cov edges, $(( $(date +%s) - start )) s"
done
