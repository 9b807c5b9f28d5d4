#include "sim/tasks/pendulum.h"

#include <algorithm>
#include <cmath>

namespace copac::sim {
namespace {

constexpr double kGravity = 10.0, kMass = 1.0, kLength = 1.0, kDt = 0.05;
constexpr double kMaxSpeed = 8.0, kMaxTorque = 2.0;

TaskSpec PendulumSpec() {
  TaskSpec spec;
  spec.id = "Pendulum-v1";
  spec.obs_dim = 3;
  spec.act_dim = 1;
  spec.act_low = {-kMaxTorque};
  spec.act_high = {kMaxTorque};
  spec.obs_low = {-1.0, -1.0, -kMaxSpeed};
  spec.obs_high = {1.0, 1.0, kMaxSpeed};
  spec.max_episode_steps = 200;
  spec.dt = kDt;
  spec.obs_float32 = true;
  return spec;
}

// wraps to [-pi, pi) with Python's floored modulo, as Gymnasium's angle_normalize
double AngleNormalize(double x) {
  const double two_pi = 2.0 * M_PI;
  double r = std::fmod(x + M_PI, two_pi);
  if (r < 0) r += two_pi;
  return r - M_PI;
}

}  // namespace

Pendulum::Pendulum() : Task(PendulumSpec()), gravity_(kGravity) {}

void Pendulum::ScaleGravity(double scale) { gravity_ = kGravity * scale; }

void Pendulum::GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec> qvel) const {
  qpos[0] = theta_;
  qvel[0] = theta_dot_;
}

void Pendulum::Observe(double* obs) const {
  obs[0] = std::cos(theta_);
  obs[1] = std::sin(theta_);
  obs[2] = theta_dot_;
}

void Pendulum::DoReset(std::mt19937_64& rng, double* obs) {
  theta_ = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
  theta_dot_ = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
  Observe(obs);
}

StepResult Pendulum::DoStep(const double* action, double* obs) {
  const double u = std::clamp(action[0], -kMaxTorque, kMaxTorque);
  const double th = theta_, thdot = theta_dot_;
  const double cost = std::pow(AngleNormalize(th), 2) + 0.1 * thdot * thdot + 0.001 * u * u;
  double new_thdot =
      thdot + (3.0 * gravity_ / (2.0 * kLength) * std::sin(th) + 3.0 / (kMass * kLength * kLength) * u) * kDt;
  new_thdot = std::clamp(new_thdot, -kMaxSpeed, kMaxSpeed);
  theta_ = th + new_thdot * kDt;
  theta_dot_ = new_thdot;
  Observe(obs);
  StepResult result;
  result.reward = -cost;
  return result;
}

void Pendulum::DoSetState(const double* qpos, const double* qvel, double* obs) {
  theta_ = qpos[0];
  theta_dot_ = qvel[0];
  Observe(obs);
}

void Pendulum::SerializeState(nn::BinaryWriter& out) const {
  out.WriteF64(theta_);
  out.WriteF64(theta_dot_);
}

void Pendulum::DeserializeState(nn::BinaryReader& in) {
  const double theta = in.ReadF64(), theta_dot = in.ReadF64();
  if (!std::isfinite(theta) || !std::isfinite(theta_dot)) {
    throw std::runtime_error(in.context() + ": pendulum state should be finite, got theta " + std::to_string(theta) +
                             ", theta_dot " + std::to_string(theta_dot));
  }
  theta_ = theta;
  theta_dot_ = theta_dot;
}

}  // namespace copac::sim
