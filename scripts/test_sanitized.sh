#!/usr/bin/env bash
# Builds the C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer (build/asan, see
# scripts/configure_asan.sh) and runs them with ctest. Any sanitizer report fails the run: UBSan
# does not recover and ASan aborts on its first error; leaks are errors too.
# Usage: scripts/test_sanitized.sh [extra ctest arguments]   Environment: CXX, JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}

bash scripts/configure_asan.sh
echo "== building"
cmake --build build/asan -j"$JOBS"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
echo "== C++ tests under ASan + UBSan"
ctest --test-dir build/asan --output-on-failure -j"$JOBS" "$@"
