#!/usr/bin/env bash
# scripts/setup.sh [--runtime] — install what sins needs on a fresh Debian machine and create .venv.
#   Debian: g++, cmake, ninja, Eigen 3.4 (libeigen3-dev), python3-venv; for development (the
#           default) also Catch2 2.13 (catch2), make and git (the install-recipe ctest), and
#           clang and libFuzzer's runtime (flight-profile builds, the sanitizer build, fuzzing).
#           The runtime mode never looks for clang: a machine without it is the normal case there
#           (tests/python/test_setup_script.py runs this script with clang hidden).
#   PyPI (into .venv): requirements.txt with --runtime (scripts/paper.sh), requirements-dev.txt
#           otherwise (scripts/test.sh; it brings clang-tidy, a newer one than Debian's).
#           Re-installed only when the requirements file changed.
# Every failure prints one line "setup: FAILED: <what> — <what to install or do>" and exits non-zero.
# Run by scripts/test.sh and scripts/paper.sh; safe to run again (idempotent, and quick then).
set -Eeuo pipefail  # -E: the ERR trap below also fires inside functions
cd "$(dirname "${BASH_SOURCE[0]}")/.."
MODE=dev
case "${1:-}" in
  --runtime) MODE=runtime ;;
  "") ;;
  *) echo "setup: FAILED: unknown argument '$1' — use scripts/setup.sh [--runtime]" >&2; exit 2 ;;
esac

# What the step now running is, and what to do when it fails: printed by the ERR trap as one line.
step="starting"; hint=""
fail() { echo "setup: FAILED: $step — $hint" >&2; }
trap 'rc=$?; fail; exit $rc' ERR

SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
pkgs="g++ cmake ninja-build libeigen3-dev python3-venv"
[ "$MODE" = dev ] && pkgs="$pkgs catch2 make git clang"
need_apt=""
for pkg in $pkgs; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt="$need_apt $pkg"
done
apt_install() {  # apt_install PKG... — quiet, non-interactive, no recommended packages
  step="apt-get install $*"
  hint="install these Debian packages by hand (as root: apt-get install $*), then run this again"
  if [ -n "$SUDO" ] && ! command -v sudo >/dev/null 2>&1; then
    step="apt-get install $* needs root and there is no sudo"; false
  fi
  # Without apt-utils, debconf prints "delaying package configuration" for every package: noise.
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$@" \
    > /dev/null 2> >(grep -v "^debconf: delaying package configuration" >&2 || true)
}
if [ -n "$need_apt" ]; then
  echo "setup: apt-get install$need_apt"
  step="apt-get update"; hint="check the network and the apt sources (as root: apt-get update)"
  $SUDO apt-get update -qq
  # shellcheck disable=SC2086
  apt_install $need_apt
fi

# libFuzzer's runtime (scripts/fuzz.sh) is only "recommended" by Debian's clang: install it
# explicitly. Development mode only; clang may be absent (then there is nothing to match).
if [ "$MODE" = dev ] && command -v clang++ >/dev/null 2>&1; then
  clang_major=$( (clang++ --version 2>/dev/null || true) | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -1)
  if [ -n "$clang_major" ] && ! dpkg -s "libclang-rt-$clang_major-dev" >/dev/null 2>&1 &&
     apt-cache show "libclang-rt-$clang_major-dev" >/dev/null 2>&1; then
    echo "setup: apt-get install libclang-rt-$clang_major-dev"
    apt_install "libclang-rt-$clang_major-dev"
  fi
fi

PY=${PYTHON:-python3}
step="finding $PY"; hint="install Python 3.9 or newer (apt-get install python3 python3-venv)"
command -v "$PY" >/dev/null 2>&1 || false
if [ ! -x .venv/bin/python ]; then
  step="$PY -m venv .venv"; hint="install python3-venv (apt-get install python3-venv), then delete .venv and run this again"
  "$PY" -m venv .venv
  step="pip install --upgrade pip in .venv"; hint="check that PyPI is reachable, then delete .venv and run this again"
  .venv/bin/python -m pip install -q --upgrade pip
fi
req=requirements.txt
[ "$MODE" = dev ] && req=requirements-dev.txt
stamp=.venv/sins-$MODE-requirements.sha256
have=$(cat requirements.txt "$req" | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$have" ]; then
  step="pip install -r $req"; hint="check that PyPI is reachable (pip's own message is above)"
  .venv/bin/python -m pip install -q -r "$req"
  echo "$have" > "$stamp"
fi
trap - ERR
