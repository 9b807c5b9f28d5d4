// The MLP brain of the Gym tasks (docs/spec.md §3.1): a healthy SAC actor obs -> 32 -> 32 -> [mean,
// log_std], acting with tanh(mean) rescaled to the task's box; lesioned by zeroing a fraction
// of the hidden-1 -> hidden-2 weights and stimulated by adding c_k to chosen hidden-2 units
// after their ReLU.
#pragma once

#include <vector>

#include "brain/brain.h"
#include "brain/brain_spec.h"
#include "nn/mlp.h"
#include "sim/task.h"

namespace copac::brain {

struct MlpBrainSettings {
  double lesion = 0.0;       // fraction p of the layer-2 weights zeroed, in [0, 1]
  uint64_t injury_seed = 0;  // orders the weights for the lesion (nested across p)
  int stim_dim = 2;          // d stimulated units of hidden layer 2
  uint64_t stim_seed = 0;    // chooses the d units
  // Throws std::invalid_argument naming the field; the brain also bounds stim_dim by the width of
  // hidden layer 2, which only the actor knows.
  void Validate() const;
};

class MlpBrain : public Brain {
 public:
  // actor: the healthy SAC actor (two hidden ReLU layers, output 2 * act_dim).
  MlpBrain(const nn::Mlp& actor, std::vector<double> act_low, std::vector<double> act_high, MlpBrainSettings settings);

  int obs_dim() const override { return net_.input_size(); }
  int act_dim() const override { return act_dim_; }
  int stim_dim() const override { return static_cast<int>(stim_units_.size()); }
  void Reset(uint64_t) override {}
  void Act(const double* obs, const double* stim, double* action) override;
  // [obs, stim] -> obs_dim + 2d ReLU -> ... -> tanh(mean): the stimulation enters as the pair
  // (relu(c), relu(-c)) carried through both hidden layers to the output weights.
  std::unique_ptr<nn::Mlp> ResponseNetwork() const override;
  // kind "mlp": the stimulated units and the lesion mask.
  BrainDescription Describe() const override;

  // The hidden-2 units that receive stimulation, sorted.
  const std::vector<int>& stim_units() const { return stim_units_; }
  // 1 where a layer-2 weight survives, 0 where the lesion removed it (rows: hidden 2).
  const nn::Matrix& lesion_mask() const { return lesion_mask_; }
  // The (lesioned) network the brain runs.
  const nn::Mlp& net() const { return net_; }

 private:
  nn::Mlp net_;
  int act_dim_;
  std::vector<int> stim_units_;
  nn::Matrix lesion_mask_;
  Eigen::VectorXf x_, h1_, h2_, out_;
};

// The registry's "mlp" (brain/brain_registry.h): the task's healthy SAC actor
// world/<task_id>/actor.mlp under spec.network_roots, lesioned and stimulated as `spec` says
// (the electrodes are ignored: the MLP brain is stimulated on stim_dim units chosen by stim_seed).
std::unique_ptr<Brain> MakeMlpBrain(const BrainSpec& spec, const sim::TaskSpec& task);

}  // namespace copac::brain
