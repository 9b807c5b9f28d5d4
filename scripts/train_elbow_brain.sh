#!/usr/bin/env bash
# The elbow brain recipe of docs/results-mrnn.md ("A teacher with the brain's latency", rows 15-17):
# a world SAC teacher that sees the elbow two steps late, as the modular RNN does (its observation
# reaches M1 through AIP and F5), smooth through an action-rate cost; then three stages of DAgger
# imitation of it, each continuing from the last brain at a lower learning rate. The brain is
# OUT/round3/<task>.rnn (not installed). On an AVX-512 machine this made the packaged elbow brain
# (719.2 +- 74.3, at commit 12ba3a5, 38 minutes); on an AVX2 one the chain is another draw (423.5).
#
#   bash scripts/train_elbow_brain.sh OUT [TEACHER_ACTOR]
#
# With TEACHER_ACTOR (e.g. the committed models/teachers/myoElbowPose1D6MRandom-v0-obs-delay2.mlp,
# the teacher this script made at commit 12ba3a5 on an AVX-512 machine) the teacher is not retrained.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: train_elbow_brain.sh OUT [TEACHER_ACTOR]}
teacher=${2:-}
task=myoElbowPose1D6MRandom-v0
py=.venv/bin/python
mkdir -p "$out"

if [ -z "$teacher" ]; then
  # The best of the evaluations every 10k steps.
  $py -m copac_cpp.experiments.train_sac --task $task --hidden 256 256 --steps 60000 \
    --obs-delay 2 --action-rate-cost 4 --eval-every 10000 --keep-best --out "$out/teacher"
  teacher=$out/teacher/best/actor.mlp
fi

imitate() {  # imitate OUT [FLAGS...]: train_mrnn on the delayed teacher
  local dir=$1
  shift
  $py -m copac_cpp.experiments.train_mrnn --task $task --expert "$teacher" --expert-delay 2 \
    --out "$dir" "$@"
}
# Eight beta-DAgger rounds from behaviour cloning, then six and six more from the brain so far.
imitate "$out/round1" --dagger-rounds 8 --dagger-episodes 64 --epochs 150 --beta 0.5 --lr-decay 0.85
later_rounds=(--expert-episodes 64 --dagger-rounds 6 --dagger-episodes 64 --epochs 100 --beta 0.3
              --lr-decay 0.9)
imitate "$out/round2" --init "$out/round1/$task.rnn" "${later_rounds[@]}" --lr 5e-4
imitate "$out/round3" --init "$out/round2/$task.rnn" "${later_rounds[@]}" --lr 3e-4
