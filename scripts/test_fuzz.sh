#!/usr/bin/env bash
# Builds the libFuzzer targets (build/asan with clang, ASan + UBSan, fuzz/CMakeLists.txt), writes the
# seed corpus from the packaged models and small saved runs, and fuzzes every target in turn.
# Any crash, sanitizer report, leak, timeout or broken property fails the script; the input
# that caused it is left in build/asan/findings/<target>/.
#
#   scripts/test_fuzz.sh                   # CI: FUZZ_SECONDS (default 25) per target
#   FUZZ_RUNS=1000000 scripts/test_fuzz.sh # the long run: 10^6 executions per target
#   FUZZ_TARGETS="fuzz_mlp fuzz_envelope" scripts/test_fuzz.sh   # a subset
set -euo pipefail
cd "$(dirname "$0")/.."

TARGETS=${FUZZ_TARGETS:-"fuzz_checksummed_file fuzz_mlp fuzz_modular_rnn fuzz_adam fuzz_sac_checkpoint fuzz_task_state fuzz_brain_state fuzz_envelope fuzz_policy_state fuzz_mbar_state fuzz_controller_model"}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-25}
RUNS=${FUZZ_RUNS:-}
JOBS=${JOBS:-2}

CXX=${CXX:-clang++} bash scripts/configure_asan.sh
echo "== building the fuzz targets in build/asan"
cmake --build build/asan -j"$JOBS" --target $TARGETS make_seed_corpus

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
rm -rf build/asan/seeds
build/asan/fuzz/make_seed_corpus build/asan/seeds

if [ -n "$RUNS" ]; then limit=(-runs="$RUNS"); else limit=(-max_total_time="$SECONDS_PER_TARGET"); fi
summary=()
for target in $TARGETS; do
  work=build/asan/corpus/$target findings=build/asan/findings/$target
  mkdir -p "$work" "$findings"
  log=build/asan/$target.log
  # the packaged networks are hundreds of kilobytes: capped inputs mutate the small seeds and the
  # large ones' headers many times faster (a MuJoCo task state, megabytes, is left whole)
  case $target in
    fuzz_mlp|fuzz_modular_rnn|fuzz_checksummed_file) cap=(-max_len=16384) ;;
    fuzz_sac_checkpoint) cap=(-max_len=65536) ;;
    *) cap=() ;;
  esac
  echo "== $target (${limit[*]} ${cap[*]:-})"
  # -timeout: one input taking longer than 20 s is a hang; new inputs go to the working corpus
  if ! build/asan/fuzz/"$target" "${limit[@]}" "${cap[@]}" -timeout=20 -print_final_stats=1 \
         -artifact_prefix="$findings/" "$work" "build/asan/seeds/$target" >"$log" 2>&1; then
    tail -n 40 "$log"
    echo "FAILED: $target (input in $findings/, log $log)"
    exit 1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$')
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "?")
  summary+=("$target: $runs executions in ${secs} s, 0 crashes")
done
echo "== fuzz summary"
printf '%s\n' "${summary[@]}"
