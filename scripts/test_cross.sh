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
status=0
# task, stim_dim, observation scale, decisions
for case in "Pendulum-v1 2 1.0 40" "myoHandReachFixed-v0 2 0.5 8"; do
  read -r task dim scale count <<<"$case"
  args=(--models models --task "$task" --f-hat "models/f_hat/$task.mlp" --stim-dim "$dim" --scale "$scale"
        --count "$count")
  "$NATIVE/examples/controller_decisions" "${args[@]}" >"$OUT/native.txt"
  qemu-aarch64 -L /usr/aarch64-linux-gnu "$CROSS/examples/controller_decisions" "${args[@]}" >"$OUT/aarch64.txt"
  # same lines; stimulation within 1e-3 absolute, value within 1e-4 relative (float rounding of
  # different instruction sets: FMA contraction, vector widths, libm)
  if ! awk -v task="$task" '
      NR == FNR { line[FNR] = $0; n = FNR; next }
      {
        split(line[FNR], a, " ")
        if (NF != length(a) || a[1] != $1) { print task ": line " FNR " differs in shape"; bad = 1; next }
        dv = a[2] - $2; if (dv < 0) dv = -dv
        scale = a[2] < 0 ? -a[2] : a[2]
        if (dv > 1e-4 * (1 + scale)) { print task ": decision " $1 " value " a[2] " vs " $2; bad = 1 }
        for (k = 3; k <= NF; ++k) {
          ds = a[k] - $k; if (ds < 0) ds = -ds
          if (ds > worst) worst = ds
          if (ds > 1e-3) { print task ": decision " $1 " stim " a[k] " vs " $k; bad = 1 }
        }
        m = FNR
      }
      END {
        if (m != n || n == 0) { print task ": " n " native lines, " m " emulated"; bad = 1 }
        printf "%s: %d decisions, native vs aarch64 largest stimulation difference %.3g\n", task, m, worst
        exit bad
      }' "$OUT/native.txt" "$OUT/aarch64.txt"; then
    status=1
  fi
done
[ $status -eq 0 ] && echo "== aarch64 decisions equal the native ones within tolerance" || echo "== MISMATCH"
exit $status
