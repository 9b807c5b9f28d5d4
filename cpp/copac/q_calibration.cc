#include "copac/q_calibration.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "nn/adam.h"

namespace copac {
namespace {

void CheckFinite(const double* v, int n, const char* what) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) throw std::invalid_argument(std::string("QCalibration::Add: ") + what + " is not finite");
  }
}

}  // namespace

void QCalibrationSettings::Validate() const {
  const FieldCheck check("QCalibrationSettings");
  check.Require(warmup_steps >= 0, "warmup_steps", ">= 0", warmup_steps);
  check.Require(episodes_per_phase >= 0, "episodes_per_phase", ">= 0", episodes_per_phase);
  check.Require(fit_period >= 1, "fit_period", ">= 1", fit_period);
  check.Require(first_episode >= 1, "first_episode", ">= 1", first_episode);
  check.Require(gamma >= 0 && gamma <= 1, "gamma", "in [0, 1]", gamma);
  check.Require(std::isfinite(lr) && lr > 0, "lr", "positive and finite", lr);
  check.Require(batch_size >= 1, "batch_size", ">= 1", batch_size);
  check.Require(max_epochs >= 1, "max_epochs", ">= 1", max_epochs);
  check.Require(patience >= 1, "patience", ">= 1", patience);
  check.Require(min_improvement >= 0, "min_improvement", ">= 0", min_improvement);
  check.Require(tau > 0 && tau <= 1, "tau", "in (0, 1]", tau);
}

SettingsRecord QCalibrationSettings::Record() const {
  SettingsRecord r;
  r.Add("warmup_steps", warmup_steps).Add("episodes_per_phase", episodes_per_phase).Add("fit_period", fit_period);
  r.Add("first_episode", first_episode).Add("gamma", gamma).Add("lr", lr).Add("batch_size", batch_size);
  r.Add("max_epochs", max_epochs).Add("patience", patience).Add("min_improvement", min_improvement).Add("tau", tau);
  return r;
}

QCalibration::QCalibration(int obs_dim, const nn::Mlp& q1, const nn::Mlp& q2, QCalibrationSettings settings,
                           uint64_t seed)
    : settings_((settings.Validate(), settings)),
      obs_dim_(obs_dim),
      act_dim_(q1.input_size() - obs_dim),
      target_{q1, q2},
      rng_(seed) {
  if (obs_dim < 1 || act_dim_ < 1 || q2.input_size() != q1.input_size() || q1.output_size() != 1 ||
      q2.output_size() != 1) {
    throw std::invalid_argument("QCalibration needs two critics (obs " + std::to_string(obs_dim) +
                                ", act) -> 1 with the same input size");
  }
}

void QCalibration::Add(const double* obs, const double* action, double reward, const double* next_obs,
                       const double* next_action, bool terminated) {
  CheckFinite(obs, obs_dim_, "obs");
  CheckFinite(action, act_dim_, "action");
  CheckFinite(&reward, 1, "reward");
  CheckFinite(next_obs, obs_dim_, "next_obs");
  CheckFinite(next_action, act_dim_, "next_action");
  for (int i = 0; i < obs_dim_; ++i) inputs_.push_back(static_cast<float>(obs[i]));
  for (int j = 0; j < act_dim_; ++j) inputs_.push_back(static_cast<float>(action[j]));
  for (int i = 0; i < obs_dim_; ++i) next_inputs_.push_back(static_cast<float>(next_obs[i]));
  for (int j = 0; j < act_dim_; ++j) next_inputs_.push_back(static_cast<float>(next_action[j]));
  rewards_.push_back(static_cast<float>(reward));
  not_done_.push_back(terminated ? 0.0f : 1.0f);
}

void QCalibration::Serialize(nn::BinaryWriter& out) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(act_dim_);
  for (const nn::Mlp& t : target_) t.Serialize(out);
  out.WriteString(copac::SaveRng(rng_));
  out.WriteFloatVector(inputs_);
  out.WriteFloatVector(next_inputs_);
  out.WriteFloatVector(rewards_);
  out.WriteFloatVector(not_done_);
}

void QCalibration::Deserialize(nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), act_dim = in.ReadI32();
  if (obs_dim != obs_dim_ || act_dim != act_dim_) {
    throw std::runtime_error(in.context() + ": the saved Q calibration has obs_dim " + std::to_string(obs_dim) +
                             " and act_dim " + std::to_string(act_dim) + ", this one " + std::to_string(obs_dim_) +
                             " and " + std::to_string(act_dim_));
  }
  for (nn::Mlp& t : target_) t.DeserializeParameters(in, "target critic");
  rng_ = copac::LoadRng(in.ReadString(), in.context());
  in.ReadFloatVector(inputs_, "the calibration inputs");
  in.ReadFloatVector(next_inputs_, "the calibration next inputs");
  in.ReadFloatVector(rewards_, "the calibration rewards");
  in.ReadFloatVector(not_done_, "the calibration done flags");
  const size_t n = rewards_.size(), width = static_cast<size_t>(obs_dim_ + act_dim_);
  if (not_done_.size() != n || inputs_.size() != n * width || next_inputs_.size() != n * width) {
    throw std::runtime_error(in.context() + ": the calibration transitions' arrays disagree on their count");
  }
}

void QCalibration::Clear() {
  inputs_.clear();
  next_inputs_.clear();
  rewards_.clear();
  not_done_.clear();
}

FitReport QCalibration::Fit(nn::Mlp& q1, nn::Mlp& q2) {
  const long n = static_cast<long>(size());
  if (n == 0) throw std::logic_error("QCalibration::Fit without data");
  if (q1.parameters().size() != target_[0].parameters().size() ||
      q2.parameters().size() != target_[1].parameters().size()) {
    throw std::invalid_argument("QCalibration::Fit: the critics differ from the ones it was built with");
  }
  nn::Mlp* critic[2] = {&q1, &q2};
  nn::Adam adam[2] = {nn::Adam(nn::AdamSettings{settings_.lr}, q1.parameters().size()),
                      nn::Adam(nn::AdamSettings{settings_.lr}, q2.parameters().size())};
  const int in = obs_dim_ + act_dim_;
  const float gamma = static_cast<float>(settings_.gamma), tau = static_cast<float>(settings_.tau);
  const FitSchedule schedule{settings_.batch_size, settings_.max_epochs, settings_.patience, settings_.min_improvement};
  return FitMinibatches(n, schedule, rng_, [&](const long* rows, long b) {
    GatherRows(inputs_, in, rows, b, batch_in_);
    GatherRows(next_inputs_, in, rows, b, batch_next_);
    // y = r + gamma * (1 - done) * min of the target critics at (s', f_hat(s', c'))
    const nn::Matrix& t1 = target_[0].Forward(batch_next_, target_ws_[0]);
    const nn::Matrix& t2 = target_[1].Forward(batch_next_, target_ws_[1]);
    y_.resize(b, 1);
    for (long r = 0; r < b; ++r) {
      y_(r, 0) = rewards_[rows[r]] + gamma * not_done_[rows[r]] * std::fmin(t1(r, 0), t2(r, 0));
    }
    double loss = 0.0;
    for (int i = 0; i < 2; ++i) {
      grad_ = critic[i]->Forward(batch_in_, ws_[i]) - y_;
      loss += 0.5 * grad_.squaredNorm() / static_cast<double>(b);  // mean over the two critics
      grad_ *= 2.0f / static_cast<float>(b);
      critic[i]->Backward(grad_, ws_[i], /*input_grad=*/false);
      adam[i].Step(critic[i]->parameters(), critic[i]->gradients());
      target_[i].parameters() += tau * (critic[i]->parameters() - target_[i].parameters());
    }
    return loss;
  });
}

}  // namespace copac
