#!/usr/bin/env bash
# scripts/paper.sh — the main job: set up, pip install sins, and reproduce the seed paper
# (Tables 2-3, Figures 4-6, report.md) into out/paper. Extra arguments go to `sins paper`,
# e.g. scripts/paper.sh --runs 100 --seed 7.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
.venv/bin/python -m pip install -q .
MPLBACKEND=Agg .venv/bin/python -m sins paper --out out/paper "$@"
