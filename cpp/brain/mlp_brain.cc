#include "brain/mlp_brain.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "brain/lesion.h"

namespace copac::brain {

void MlpBrainSettings::Validate() const {
  const FieldCheck check("MlpBrainSettings");
  check.Require(lesion >= 0 && lesion <= 1, "lesion", "in [0, 1]", lesion);
  check.Require(stim_dim >= 1, "stim_dim", ">= 1", stim_dim);
}

MlpBrain::MlpBrain(const nn::Mlp& actor, std::vector<double> low, std::vector<double> high, MlpBrainSettings settings)
    : Brain(std::move(low), std::move(high)), net_(actor), act_dim_(static_cast<int>(act_low().size())) {
  const std::vector<int>& sizes = net_.settings().sizes;
  if (sizes.size() != 4 || net_.settings().hidden != nn::Activation::kRelu) {
    throw std::invalid_argument("MlpBrain needs an actor with two hidden ReLU layers, got " +
                                std::to_string(sizes.size() - 2) + " hidden layers");
  }
  if (sizes[3] != 2 * act_dim_ || act_high().size() != act_low().size()) {
    throw std::invalid_argument("MlpBrain: actor outputs " + std::to_string(sizes[3]) +
                                " values, expected 2 x act_dim = " + std::to_string(2 * act_dim_));
  }
  settings.Validate();
  const int hidden2 = sizes[2], hidden1 = sizes[1];
  FieldCheck("MlpBrainSettings")
      .Require(settings.stim_dim <= hidden2, "stim_dim",
               "in [1, " + std::to_string(hidden2) + "] (the units of hidden layer 2)", settings.stim_dim);
  // lesion: the first floor(p * n) entries of a seeded order of the layer-2 weights
  const int n = hidden1 * hidden2;
  const int removed = LesionCount(settings.lesion, n);
  const std::vector<int> order = SeededPermutation(n, settings.injury_seed);
  lesion_mask_ = nn::Matrix::Ones(hidden2, hidden1);
  auto w = net_.weight(1);
  for (int i = 0; i < removed; ++i) {
    lesion_mask_.data()[order[i]] = 0.0f;
    w.data()[order[i]] = 0.0f;
  }
  // stimulated units: the first d of a seeded order of hidden-2 units, sorted
  const std::vector<int> units = SeededPermutation(hidden2, settings.stim_seed);
  stim_units_.assign(units.begin(), units.begin() + settings.stim_dim);
  std::sort(stim_units_.begin(), stim_units_.end());
  x_.resize(sizes[0]);
  h1_.resize(hidden1);
  h2_.resize(hidden2);
  out_.resize(sizes[3]);
}

void MlpBrain::Act(const double* obs, const double* stim, double* action) {
  for (int i = 0; i < obs_dim(); ++i) x_[i] = static_cast<float>(obs[i]);
  h1_.noalias() = net_.weight(0) * x_;
  h1_ = (h1_ + net_.bias(0)).cwiseMax(0.0f);
  h2_.noalias() = net_.weight(1) * h1_;
  h2_ = (h2_ + net_.bias(1)).cwiseMax(0.0f);
  for (size_t k = 0; k < stim_units_.size(); ++k) h2_[stim_units_[k]] += static_cast<float>(stim[k]);
  out_.noalias() = net_.weight(2) * h2_;
  out_ += net_.bias(2);
  for (int j = 0; j < act_dim_; ++j) action[j] = Rescale(j, std::tanh(static_cast<double>(out_[j])));
}

BrainDescription MlpBrain::Describe() const {
  BrainDescription d;
  d.kind = "mlp";
  d.parts = {{"stim_units", stim_units_}, {"lesion_mask", lesion_mask_}};
  return d;
}

std::unique_ptr<nn::Mlp> MlpBrain::ResponseNetwork() const {
  // h2 + E c feeds the heads; c = relu(c) - relu(-c) passes both ReLU layers unchanged
  const std::vector<int>& sizes = net_.settings().sizes;
  const int n_obs = sizes[0], hidden1 = sizes[1], hidden2 = sizes[2], d = stim_dim();
  auto net = std::make_unique<nn::Mlp>(nn::MlpSettings{
      {n_obs + d, hidden1 + 2 * d, hidden2 + 2 * d, act_dim_}, nn::Activation::kRelu, nn::Activation::kTanh});
  net->parameters().setZero();
  auto w0 = net->weight(0), w1 = net->weight(1), w2 = net->weight(2);
  w0.topLeftCorner(hidden1, n_obs) = net_.weight(0);
  net->bias(0).head(hidden1) = net_.bias(0);
  w1.topLeftCorner(hidden2, hidden1) = net_.weight(1);
  net->bias(1).head(hidden2) = net_.bias(1);
  w2.leftCols(hidden2) = net_.weight(2).topRows(act_dim_);
  net->bias(2) = net_.bias(2).head(act_dim_);
  for (int k = 0; k < d; ++k) {
    w0(hidden1 + k, n_obs + k) = 1.0f;
    w0(hidden1 + d + k, n_obs + k) = -1.0f;
    w1(hidden2 + k, hidden1 + k) = 1.0f;
    w1(hidden2 + d + k, hidden1 + d + k) = 1.0f;
    w2.col(hidden2 + k) = net_.weight(2).topRows(act_dim_).col(stim_units_[k]);
    w2.col(hidden2 + d + k) = -net_.weight(2).topRows(act_dim_).col(stim_units_[k]);
  }
  return net;
}

std::unique_ptr<Brain> MakeMlpBrain(const BrainSpec& spec, const sim::TaskSpec& task) {
  const std::string path =
      FindNetwork(spec, "world/" + spec.task_id + "/actor.mlp",
                  "train it with python -m copac_cpp.experiments.train_world_sac --install models/world "
                  "(then reinstall the package), or run with --train-missing");
  return std::make_unique<MlpBrain>(nn::Mlp::Load(path), task.act_low, task.act_high,
                                    MlpBrainSettings{spec.lesion, spec.injury_seed, spec.stim_dim, spec.stim_seed});
}

}  // namespace copac::brain
