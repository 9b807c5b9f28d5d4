#!/usr/bin/env bash
# Configures build/asan: the C++ library and tests under AddressSanitizer + UndefinedBehaviorSanitizer
# (-O1, line tables, UBSan without recovery), no benchmarks, no Python. With clang it also holds the
# libFuzzer targets (COPAC_BUILD_FUZZ: the library gets libFuzzer's coverage hooks, which are no-ops
# in the test executables), so scripts/test_sanitized.sh and scripts/test_fuzz.sh share one
# sanitized library instead of compiling it twice. Usage: scripts/configure_asan.sh [compiler]
set -euo pipefail
cd "$(dirname "$0")/.."

CXX=${1:-${CXX:-$(command -v clang++ || command -v g++)}}
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fuzz=OFF
"$CXX" --version | grep -q clang && fuzz=ON
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
echo "== configuring build/asan with $CXX (fuzz targets: $fuzz)"
# -O1: the sanitizers' usual level; it builds about twice as fast as -O2 on this code
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" "${launcher[@]}" \
      -DCOPAC_BUILD_TESTS=ON -DCOPAC_BUILD_BENCH=OFF -DCOPAC_BUILD_PYTHON=OFF -DCOPAC_BUILD_FUZZ=$fuzz \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
