#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), then builds and runs the C++ tests (ctest), the Python
# tests (pytest) and ruff's checks, the controller's aarch64 build under emulation, the C++ tests
# under ASan + UBSan and a short fuzz run of every loader.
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
echo "== Python house rules (pyproject.toml's ruff configuration)"
.venv/bin/ruff check python tests bench
.venv/bin/ruff format --check python tests bench
echo "== C++ house style (.clang-format)"
git ls-files '*.h' '*.cc' | xargs clang-format --dry-run --Werror
echo "== the controller for aarch64, under qemu"
bash scripts/test_cross.sh
echo "== C++ tests under ASan + UBSan"
# Left out: four learning tests (thousands of SAC/CQL updates or searches, 5-12 min each under the
# sanitizers); the same update and search code runs in the faster tests of these classes.
ASAN_SKIP="Cql.OutOfDataQIsBelowPlainSacOnTheSameData|SacTrainer.LearnsPendulumInAFewThousandSteps|\
GreedyOraclePolicy.RecoversAnInjuryTheElectrodesCanReach|CopacAgent.CalibratesQOnModelRolloutsFromTheFourthEpisode"
bash scripts/test_sanitized.sh -E "$ASAN_SKIP"
echo "== short fuzz run (every loader and the envelope)"
FUZZ_SECONDS=${FUZZ_SECONDS:-15} bash scripts/test_fuzz.sh
