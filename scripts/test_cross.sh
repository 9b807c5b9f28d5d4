#!/usr/bin/env bash
# Builds the deployable controller (cpp/controller) for aarch64 with Debian's cross toolchain,
# runs its decisions under user-mode emulation and compares them with the native build's for the
# same packaged networks and observations. Needs g++-aarch64-linux-gnu and qemu-user (apt).
#   scripts/test_cross.sh [native build dir (default build/controller-native)]
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in aarch64-linux-gnu-g++ qemu-aarch64; do
  command -v "$tool" >/dev/null || { echo "test_cross: $tool missing (apt-get install g++-aarch64-linux-gnu qemu-user)"; exit 1; }
done
NATIVE=${1:-build/controller-native}
CROSS=build/controller-aarch64
JOBS=${JOBS:-2}
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

echo "== native controller build ($NATIVE)"
cmake -S . -B "$NATIVE" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOPAC_CONTROLLER_ONLY=ON "${LAUNCHER[@]}" >/dev/null
cmake --build "$NATIVE" -j"$JOBS" --target controller_decisions firmware_loop
echo "== aarch64 controller build ($CROSS)"
cmake -S . -B "$CROSS" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOPAC_CONTROLLER_ONLY=ON -DCOPAC_NATIVE=OFF \
      -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-toolchain.cmake "${LAUNCHER[@]}" >/dev/null
cmake --build "$CROSS" -j"$JOBS" --target controller_decisions firmware_loop
file "$CROSS/examples/controller_decisions" | grep -q "ARM aarch64" || { echo "test_cross: not an aarch64 binary"; exit 1; }
# the cross binaries, too, link no MuJoCo, Python, BLAS or training code
cmake -DNM=aarch64-linux-gnu-nm -DREADELF=aarch64-linux-gnu-readelf \
      "-DBINARIES=$CROSS/examples/controller_decisions;$CROSS/examples/firmware_loop" \
      -P tests/cpp/controller/check_link.cmake
echo "== aarch64 firmware_loop size (text data bss)"
aarch64-linux-gnu-size "$CROSS/examples/firmware_loop" "$CROSS/examples/controller_decisions"

OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
EMU=(qemu-aarch64 -L /usr/aarch64-linux-gnu "$CROSS/examples/controller_decisions")
status=0
# task, observation scale, decisions
for case in "Pendulum-v1 1.0 40" "myoHandReachFixed-v0 0.5 8"; do
  read -r task scale count <<<"$case"
  args=(--models models --task "$task" --f-hat "models/f_hat/$task.mlp" --stim-dim 2 --scale "$scale"
        --count "$count")
  "$NATIVE/examples/controller_decisions" "${args[@]}" >"$OUT/native.txt"
  "${EMU[@]}" "${args[@]}" >"$OUT/aarch64.txt"
  # each build's decisions under the other's numerics
  "${EMU[@]}" "${args[@]}" --evaluate "$OUT/native.txt" >"$OUT/native_on_aarch64.txt"
  "$NATIVE/examples/controller_decisions" "${args[@]}" --evaluate "$OUT/aarch64.txt" >"$OUT/aarch64_on_native.txt"
  # Tolerances (relative to 1 + |J|): 1e-5 for the objective at fixed stimulations, 1e-4 for the
  # searched values and for each build's decision under the other build (float rounding of
  # different instruction sets: FMA contraction, vector widths, libm). Where the objective has a
  # ridge (f-hat's tanh saturating) the two searches may stop at different points of it; those
  # decisions are counted, and must be equally good under both builds' numerics.
  if ! awk -v task="$task" '
      function abs(x) { return x < 0 ? -x : x }
      function check(a, b, tol, what) {
        if (abs(a - b) > tol * (1 + abs(a))) { printf "%s: %s: %.9g vs %.9g\n", task, what, a, b; bad = 1 }
        if (abs(a - b) / (1 + abs(a)) > worst[what]) worst[what] = abs(a - b) / (1 + abs(a))
      }
      FILENAME ~ /\/native.txt$/  { native[$1, $2] = $0; next }
      FILENAME ~ /\/aarch64.txt$/ { emulated[$1, $2] = $0; next }
      FILENAME ~ /native_on_aarch64/ { cross_n[$2] = $3; next }
      FILENAME ~ /aarch64_on_native/ { cross_a[$2] = $3; next }
      END {
        for (i = 0; ("d", i) in native; ++i) {
          if (!(("d", i) in emulated)) { print task ": decision " i " missing under emulation"; bad = 1; continue }
          split(native["d", i], nd, " "); split(emulated["d", i], ed, " ")
          split(native["p", i], np, " "); split(emulated["p", i], ep, " ")
          for (k = 3; k <= length(np); ++k) check(np[k], ep[k], 1e-5, "objective at fixed stimulations")
          check(nd[3], ed[3], 1e-4, "searched value")
          check(ed[3], cross_n[i], 1e-4, "native decision under aarch64")
          check(nd[3], cross_a[i], 1e-4, "aarch64 decision under native")
          same = 1
          for (k = 4; k <= length(nd); ++k) if (abs(nd[k] - ed[k]) > 1e-3) same = 0
          equal += same
        }
        if (i == 0) { print task ": no decisions"; bad = 1 }
        printf "%s: %d decisions, %d with the same stimulation (within 1e-3); largest relative differences:", task, i, equal
        printf " fixed-stimulation objective %.2g, searched value %.2g, cross-evaluated %.2g / %.2g\n",
               worst["objective at fixed stimulations"], worst["searched value"],
               worst["native decision under aarch64"], worst["aarch64 decision under native"]
        exit bad
      }' "$OUT/native.txt" "$OUT/aarch64.txt" "$OUT/native_on_aarch64.txt" "$OUT/aarch64_on_native.txt"; then
    status=1
  fi
done
echo "== aarch64 firmware loop under emulation (latencies are qemu's, not a Cortex-A's; allocations are real)"
qemu-aarch64 -L /usr/aarch64-linux-gnu "$CROSS/examples/firmware_loop" --models models --task Pendulum-v1 \
    --f-hat models/f_hat/Pendulum-v1.mlp --rates 130 --seconds 0.5 | tee "$OUT/loop.txt"
grep -q " 0 allocations; 0 non-ok" "$OUT/loop.txt" || { echo "test_cross: the emulated loop allocated or failed"; status=1; }
[ $status -eq 0 ] && echo "== aarch64 decisions equal the native ones within tolerance" || echo "== MISMATCH"
exit $status
