#include "copac/brain_model.h"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "copac/early_stop.h"

namespace copac {

void BrainModelSettings::Validate() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw std::invalid_argument(std::string("BrainModelSettings.") + field + " should be " + expected);
  };
  if (hidden.empty()) fail("hidden", "non-empty");
  if (!(lr > 0)) fail("lr", "positive");
  if (batch_size < 1) fail("batch_size", ">= 1");
  if (max_epochs < 1) fail("max_epochs", ">= 1");
  if (patience < 1) fail("patience", ">= 1");
  if (!(min_improvement >= 0)) fail("min_improvement", ">= 0");
  if (fit_period < 1) fail("fit_period", ">= 1");
  if (min_transitions < 1) fail("min_transitions", ">= 1");
}

BrainModel::BrainModel(int obs_dim, int stim_dim, std::vector<double> act_low, std::vector<double> act_high,
                       BrainModelSettings settings, uint64_t seed)
    : obs_dim_(obs_dim),
      stim_dim_(stim_dim),
      act_dim_(static_cast<int>(act_low.size())),
      low_(std::move(act_low)),
      high_(std::move(act_high)),
      settings_((settings.Validate(), std::move(settings))),
      net_(nn::StackedMlp(obs_dim + stim_dim, settings_.hidden, act_dim_, nn::Activation::kRelu,
                          nn::Activation::kTanh)),
      rng_(seed) {
  if (obs_dim < 1 || stim_dim < 1 || act_dim_ < 1 || high_.size() != low_.size()) {
    throw std::invalid_argument("BrainModel needs positive dimensions and matching action bounds");
  }
  std::mt19937_64 init(rng_());
  net_.InitUniform(init);
  one_.resize(1, obs_dim + stim_dim);
}

void BrainModel::Add(const double* obs, const double* stim, const double* world_action) {
  for (int i = 0; i < obs_dim_; ++i) {
    if (!std::isfinite(obs[i])) throw std::invalid_argument("BrainModel::Add: obs is not finite");
  }
  for (int k = 0; k < stim_dim_; ++k) {
    if (!std::isfinite(stim[k])) throw std::invalid_argument("BrainModel::Add: stimulation is not finite");
  }
  for (int j = 0; j < act_dim_; ++j) {
    if (!std::isfinite(world_action[j])) throw std::invalid_argument("BrainModel::Add: world action is not finite");
  }
  for (int i = 0; i < obs_dim_; ++i) inputs_.push_back(static_cast<float>(obs[i]));
  for (int k = 0; k < stim_dim_; ++k) inputs_.push_back(static_cast<float>(stim[k]));
  // target: the world action scaled from the task's box to [-1, 1]
  for (int j = 0; j < act_dim_; ++j) {
    targets_.push_back(static_cast<float>(2.0 * (world_action[j] - low_[j]) / (high_[j] - low_[j]) - 1.0));
  }
}

FitReport BrainModel::Fit() {
  const long n = static_cast<long>(size());
  if (n == 0) throw std::logic_error("BrainModel::Fit without data");
  const int in = obs_dim_ + stim_dim_;
  nn::Adam adam(nn::AdamSettings{settings_.lr}, net_.parameters().size());
  std::vector<long> order(n);
  std::iota(order.begin(), order.end(), 0);
  EarlyStop early_stop(settings_.patience, settings_.min_improvement);
  FitReport report;
  for (int epoch = 0; epoch < settings_.max_epochs; ++epoch) {
    for (long i = n - 1; i > 0; --i) std::swap(order[i], order[rl::UniformIndex(rng_, i + 1)]);
    double total = 0.0;
    long batches = 0;
    for (long start = 0; start < n; start += settings_.batch_size) {
      const long b = std::min<long>(settings_.batch_size, n - start);
      batch_in_.resize(b, in);
      batch_target_.resize(b, act_dim_);
      for (long r = 0; r < b; ++r) {
        const long k = order[start + r];
        for (int c = 0; c < in; ++c) batch_in_(r, c) = inputs_[k * in + c];
        for (int c = 0; c < act_dim_; ++c) batch_target_(r, c) = targets_[k * act_dim_ + c];
      }
      const nn::Matrix& y = net_.Forward(batch_in_, ws_);
      grad_ = y - batch_target_;
      total += grad_.squaredNorm() / static_cast<double>(grad_.size());
      grad_ *= 2.0f / static_cast<float>(grad_.size());
      net_.Backward(grad_, ws_, /*input_grad=*/false);
      adam.Step(net_.parameters(), net_.gradients());
      ++batches;
    }
    report.epochs = epoch + 1;
    report.loss = total / batches;
    if (early_stop.Stop(report.loss)) break;
  }
  return report;
}

bool BrainModel::FitDue(int step_in_episode) const {
  return step_in_episode % settings_.fit_period == 0 && static_cast<int>(size()) >= settings_.min_transitions;
}

void BrainModel::PredictUnit(const double* obs, const double* stim, double* unit_action) {
  for (int i = 0; i < obs_dim_; ++i) one_(0, i) = static_cast<float>(obs[i]);
  for (int k = 0; k < stim_dim_; ++k) one_(0, obs_dim_ + k) = static_cast<float>(stim[k]);
  const nn::Matrix& y = net_.Forward(one_, predict_ws_);
  for (int j = 0; j < act_dim_; ++j) unit_action[j] = y(0, j);
}

}  // namespace copac
