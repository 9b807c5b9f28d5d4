#!/usr/bin/env bash
# Sets up copac on a fresh Debian 12 machine: system packages, a virtualenv in .venv with the
# package and its test extras, and the third-party task models. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(build-essential cmake ninja-build pkg-config python3-dev python3-venv
              libmujoco-dev libqhull-dev libeigen3-dev libceres-dev libgtest-dev libbenchmark-dev
              libopenblas-dev g++-aarch64-linux-gnu qemu-user
              libegl-dev libegl-mesa0 libgl1-mesa-dri  # headless EGL for the offscreen renderer (llvmpipe)
              clang libclang-rt-14-dev  # clang + its sanitizer and libFuzzer runtimes: scripts/test_sanitized.sh, test_fuzz.sh
              clang-format)             # the C++ house style (.clang-format), checked by scripts/test.sh
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "== installing system packages: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "== creating .venv with $($PYTHON --version)"
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
# wheel: moviepy 1.0.3 (a test extra) is an sdist, built without isolation by the line below
.venv/bin/python -m pip install -q "scikit-build-core>=0.8" "pybind11>=2.12" wheel
echo "== building and installing copac_cpp"
.venv/bin/python -m pip install -q --no-build-isolation ".[test]"
echo "== installing task models"
.venv/bin/python -m copac_cpp.assets
