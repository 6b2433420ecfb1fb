#!/usr/bin/env bash
# scripts/stubs.sh — regenerate python/sins/_core.pyi from the built extension (pybind11-stubgen).
# Run after changing any bindings/*.cpp; tests/python/test_stubs.py fails while the stub is stale.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD=${1:-build/ci-release}
.venv/bin/python -m pip install -q pybind11-stubgen
tmp=$(mktemp -d)
PYTHONPATH="$BUILD/python" .venv/bin/pybind11-stubgen sins._core -o "$tmp"
cp "$tmp/sins/_core.pyi" python/sins/_core.pyi
echo "updated python/sins/_core.pyi"
