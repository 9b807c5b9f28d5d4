#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), then builds and runs the C++ tests (ctest) and the
# Python tests (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

echo "== building C++ tests and benchmarks"
cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOPAC_BUILD_TESTS=ON \
      -DCOPAC_BUILD_BENCH=ON -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build/cpp -j2
echo "== C++ tests"
ctest --test-dir build/cpp --output-on-failure -j2
echo "== Python tests"
.venv/bin/python -m pytest -q tests/python
