#!/usr/bin/env bash
# The elbow study of docs/results-stroke.md: the packaged modular RNN brain, lesion 0.5, injury
# seeds 0-2, 25 patient episodes each evaluated on the same 10, with the oracle bound. On bryan's 16
# electrodes the paper's CopAC, CopAC whose f-hat reads the previous world action, and that variant
# without Q calibration; on the placements chosen after the injury (perilesional, probe) and on
# icml's two electrodes, the previous-action variant. The two bryan sweeps took 17 minutes with one
# worker (commit a025859); the whole script has not been timed. The sweeps resume where they
# stopped; the tables go to OUT/tables.md.
#
#   bash scripts/stroke_elbow_study.sh OUT
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: stroke_elbow_study.sh OUT}
py=.venv/bin/python
common=(--tasks myoElbowPose1D6MRandom-v0 --brain mrnn --lesions 0.5 --seeds 0 1 2 --episodes 25
        --eval-episodes 10 --oracle --workers 2)
sweep() { $py -m copac_cpp.experiments.sweep "${common[@]}" "$@"; }

bryan=(--electrodes bryan --stim-dim 16 --out "$out/bryan")
sweep "${bryan[@]}" --methods copac
sweep "${bryan[@]}" --methods copac copac-no-qupdate --model-previous-action
for placement in perilesional probe; do
  sweep --electrodes $placement --stim-dim 16 --out "$out/$placement" --methods copac --model-previous-action
done
sweep --electrodes icml --stim-dim 2 --out "$out/icml" --methods copac --model-previous-action

for placement in bryan perilesional probe icml; do
  echo "\`python -m copac_cpp.experiments.results_table $out/$placement --episodes 0 10 25\`:"
  echo
  $py -m copac_cpp.experiments.results_table "$out/$placement" --episodes 0 10 25
  echo
done > "$out/tables.md"
echo "tables: $out/tables.md"
