#!/usr/bin/env bash
# The elbow study of docs/results-stroke.md ("The elbow with a healthy brain at its teacher's
# level"): the packaged modular RNN brain, lesion 0.5, injury seeds 0-2, 25 patient episodes each
# evaluated on the same 10, with the oracle bound. On bryan's 16 electrodes the paper's CopAC; on
# bryan's and on the placements chosen after the injury (perilesional, probe), CopAC whose f-hat
# reads the previous world action, without and with the electrodes' recording; the recording
# variant again with Q calibrated from the first episode (OUT/PLACEMENT/q1) and without Q
# calibration (OUT/PLACEMENT/no-q, the hand's best variant); results_table reads the subfolders
# into their placement's table, and --paired "copac +action +recorded" pairs them by injury. On
# icml's two electrodes and on the probe's K = 2, 4, 8 most responsive sites (OUT/probe-K) the
# previous-action variant. The sweeps resume where they stopped; the tables go to OUT/tables.md.
#
#   bash scripts/stroke_elbow_study.sh OUT
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: stroke_elbow_study.sh OUT}
py=.venv/bin/python
common=(--tasks myoElbowPose1D6MRandom-v0 --brain mrnn --lesions 0.5 --seeds 0 1 2 --episodes 25
        --eval-episodes 10 --workers 2)
sweep() { $py -m copac_cpp.experiments.sweep "${common[@]}" --oracle "$@"; }
# for a subfolder: its injuries are the parent folder's, whose bound results_table already has
sweep_without_bound() { $py -m copac_cpp.experiments.sweep "${common[@]}" "$@"; }

sweep --electrodes bryan --stim-dim 16 --out "$out/bryan" --methods copac
for placement in bryan perilesional probe; do
  sweep --electrodes $placement --stim-dim 16 --out "$out/$placement" --methods copac --model-previous-action
  sweep --electrodes $placement --stim-dim 16 --out "$out/$placement" --methods copac --model-previous-action \
    --model-recorded
  sweep_without_bound --electrodes $placement --stim-dim 16 --out "$out/$placement/q1" --methods copac --model-previous-action \
    --model-recorded --calibration-first-episode 1
  sweep_without_bound --electrodes $placement --stim-dim 16 --out "$out/$placement/no-q" --methods copac-no-qupdate \
    --model-previous-action --model-recorded
done
sweep --electrodes icml --stim-dim 2 --out "$out/icml" --methods copac --model-previous-action
for k in 2 4 8; do
  sweep --electrodes probe --stim-dim $k --out "$out/probe-$k" --methods copac --model-previous-action
done

for placement in bryan perilesional probe icml probe-2 probe-4 probe-8; do
  echo "\`python -m copac_cpp.experiments.results_table $out/$placement --episodes 0 10 25\`:"
  echo
  $py -m copac_cpp.experiments.results_table "$out/$placement" --episodes 0 10 25
  echo
done > "$out/tables.md"
echo "tables: $out/tables.md"
