#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), then builds and runs the C++ tests (ctest) and the
# Python tests (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

# The report test opens a generated report in headless Chromium (only the tests need a browser).
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "== installing chromium for the report test"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium
fi

echo "== building C++ tests and benchmarks"
cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOPAC_BUILD_TESTS=ON \
      -DCOPAC_BUILD_BENCH=ON -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build/cpp -j2
echo "== C++ tests"
ctest --test-dir build/cpp --output-on-failure -j2
echo "== Python tests"
.venv/bin/python -m pytest -q tests/python
