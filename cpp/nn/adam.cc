#include "nn/adam.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac::nn {

void AdamSettings::Validate() const {
  const FieldCheck check("AdamSettings");
  check.Require(std::isfinite(lr) && lr > 0, "lr", "positive and finite", lr);
  check.Require(beta1 >= 0 && beta1 < 1, "beta1", "in [0, 1)", beta1);
  check.Require(beta2 >= 0 && beta2 < 1, "beta2", "in [0, 1)", beta2);
  check.Require(std::isfinite(eps) && eps > 0, "eps", "positive and finite", eps);
  check.Require(std::isfinite(weight_decay) && weight_decay >= 0, "weight_decay", ">= 0", weight_decay);
}

Adam::Adam(AdamSettings settings, Eigen::Index num_params) : settings_(settings) {
  settings_.Validate();
  m_ = Vector::Zero(num_params);
  v_ = Vector::Zero(num_params);
}

void Adam::set_lr(float lr) {
  AdamSettings s = settings_;
  s.lr = lr;
  s.Validate();
  settings_ = s;
}

void Adam::Reset() {
  m_.setZero();
  v_.setZero();
  t_ = 0;
}

void Adam::Step(Eigen::Ref<Vector> params, const Eigen::Ref<const Vector>& grads) {
  if (params.size() != m_.size() || grads.size() != m_.size()) {
    throw std::invalid_argument("Adam::Step expects " + std::to_string(m_.size()) + " parameters and gradients, got " +
                                std::to_string(params.size()) + " and " + std::to_string(grads.size()));
  }
  ++t_;
  const float b1 = settings_.beta1, b2 = settings_.beta2;
  const double bias1 = 1.0 - std::pow(static_cast<double>(b1), static_cast<double>(t_));
  const double bias2 = 1.0 - std::pow(static_cast<double>(b2), static_cast<double>(t_));
  const float step_size = static_cast<float>(settings_.lr / bias1);
  const float inv_sqrt_bias2 = static_cast<float>(1.0 / std::sqrt(bias2));
  // g + wd * p is an expression, evaluated inside each vectorised pass
  const auto grad = grads.array() + settings_.weight_decay * params.array();
  m_.array() = b1 * m_.array() + (1.0f - b1) * grad;
  v_.array() = b2 * v_.array() + (1.0f - b2) * grad.square();
  params.array() -= step_size * m_.array() / (v_.array().sqrt() * inv_sqrt_bias2 + settings_.eps);
}

void Adam::Serialize(BinaryWriter& out) const {
  out.WriteU64(static_cast<uint64_t>(m_.size()));
  out.WriteU64(static_cast<uint64_t>(t_));
  out.WriteFloats(m_.data(), m_.size());
  out.WriteFloats(v_.data(), v_.size());
}

void Adam::Deserialize(BinaryReader& in) {
  const uint64_t n = in.ReadU64();
  if (n != static_cast<uint64_t>(m_.size())) {
    throw std::runtime_error(in.context() + ": Adam state holds " + std::to_string(n) + " moments, the network has " +
                             std::to_string(m_.size()) + " parameters");
  }
  // a step count past 2^53 is no run's (and t + 1 must not overflow on the next step)
  const uint64_t t = in.ReadU64();
  if (t > (1ULL << 53)) {
    throw std::runtime_error(in.context() + ": Adam step count should be in [0, 2^53], got " + std::to_string(t));
  }
  // read into copies, so that a rejected state leaves the optimiser as it was
  Vector m(m_.size()), v(v_.size());
  in.ReadFloats(m.data(), n);
  in.ReadFloats(v.data(), n);
  if (!m.allFinite()) throw std::runtime_error(in.context() + ": Adam first moment is not finite");
  if (!v.allFinite() || (v.array() < 0.0f).any()) {
    throw std::runtime_error(in.context() + ": Adam second moment should be finite and >= 0");
  }
  m_ = m;
  v_ = v;
  t_ = static_cast<long>(t);
}

}  // namespace copac::nn
