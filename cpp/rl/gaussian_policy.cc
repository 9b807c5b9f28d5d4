#include "rl/gaussian_policy.h"

#include <cmath>
#include <stdexcept>

namespace copac::rl {
namespace {
// SB3's epsilon in log(1 - tanh(u)^2 + eps)
constexpr float kTanhEps = 1e-6f;
constexpr float kHalfLogTwoPi = 0.91893853320467274f;

}  // namespace

SquashedGaussianPolicy::SquashedGaussianPolicy(int obs_dim, int act_dim, const std::vector<int>& hidden)
    : net_(nn::StackedMlp(obs_dim, hidden, 2 * act_dim, nn::Activation::kRelu, nn::Activation::kIdentity)),
      act_dim_(act_dim) {}

void SquashedGaussianPolicy::Sample(const Eigen::Ref<const Matrix>& obs, PolicySample& s) const {
  const Matrix& out = net_.Forward(obs, s.ws);
  const long b = out.rows();
  const int a = act_dim_;
  if (s.noise.rows() != b || s.noise.cols() != a) {
    throw std::invalid_argument("PolicySample.noise should be " + std::to_string(b) + " x " + std::to_string(a));
  }
  s.action.resize(b, a);
  s.std.resize(b, a);
  s.in_range.resize(b, a);
  s.log_prob.resize(b);
  for (long i = 0; i < b; ++i) {
    float log_prob = 0.0f;
    for (int j = 0; j < a; ++j) {
      const float raw = out(i, a + j);
      const float log_std = std::fmin(std::fmax(raw, kLogStdMin), kLogStdMax);
      const float std = std::exp(log_std);
      const float eps = s.noise(i, j);
      const float act = std::tanh(out(i, j) + std * eps);
      s.std(i, j) = std;
      s.in_range(i, j) = (raw >= kLogStdMin && raw <= kLogStdMax) ? 1.0f : 0.0f;
      s.action(i, j) = act;
      log_prob += -0.5f * eps * eps - log_std - kHalfLogTwoPi - std::log(1.0f - act * act + kTanhEps);
    }
    s.log_prob[i] = log_prob;
  }
}

void SquashedGaussianPolicy::Mean(const Eigen::Ref<const Matrix>& obs, nn::MlpWorkspace& ws, Matrix& action) const {
  const Matrix& out = net_.Forward(obs, ws);
  action = out.leftCols(act_dim_).array().tanh();
}

// With u = mean + std * eps and a = tanh(u), the Gaussian term of log_prob is
// -eps^2/2 - log_std - const, whose only dependence on the outputs is -log_std; the tanh
// correction -log(1 - a^2 + e) adds 2 a (1 - a^2) / (1 - a^2 + e) to dlog_prob/du.
void SquashedGaussianPolicy::Backward(const Eigen::Ref<const Matrix>& grad_action,
                                      const Eigen::Ref<const Vector>& grad_log_prob, PolicySample& s) {
  const long b = s.action.rows();
  const int a = act_dim_;
  s.grad_out.resize(b, 2 * a);
  for (long i = 0; i < b; ++i) {
    const float glp = grad_log_prob[i];
    for (int j = 0; j < a; ++j) {
      const float act = s.action(i, j);
      const float one_minus = 1.0f - act * act;
      const float grad_u = grad_action(i, j) * one_minus + glp * 2.0f * act * one_minus / (one_minus + kTanhEps);
      s.grad_out(i, j) = grad_u;
      s.grad_out(i, a + j) = (grad_u * s.std(i, j) * s.noise(i, j) - glp) * s.in_range(i, j);
    }
  }
  net_.Backward(s.grad_out, s.ws, /*input_grad=*/false);
}

}  // namespace copac::rl
