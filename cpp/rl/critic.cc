#include "rl/critic.h"

#include <cmath>

namespace copac::rl {

nn::Mlp NewCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, Rng& rng) {
  nn::Mlp net(nn::StackedMlp(obs_dim + act_dim, hidden, 1, nn::Activation::kRelu, nn::Activation::kIdentity));
  std::mt19937_64 engine(rng());
  net.InitUniform(engine);
  return net;
}

double TwinMinActorLoss(const nn::Matrix& q1, const nn::Matrix& q2, const nn::Vector& log_prob, float alpha,
                        nn::Matrix& grad1, nn::Matrix& grad2) {
  const int b = static_cast<int>(q1.rows());
  const float inv_b = 1.0f / static_cast<float>(b);
  grad1.resize(b, 1);
  grad2.resize(b, 1);
  double loss = 0.0;
  for (int i = 0; i < b; ++i) {
    const bool first = q1(i, 0) <= q2(i, 0);
    loss += (alpha * log_prob[i] - (first ? q1(i, 0) : q2(i, 0))) * inv_b;
    grad1(i, 0) = first ? -inv_b : 0.0f;
    grad2(i, 0) = first ? 0.0f : -inv_b;
  }
  return loss;
}

void SoftTdTarget(const nn::Matrix& q1_next, const nn::Matrix& q2_next, const nn::Vector& next_log_prob,
                  const nn::Vector& reward, const nn::Vector& not_done, float alpha, float gamma, nn::Vector& y) {
  const Eigen::Index b = reward.size();
  y.resize(b);
  for (Eigen::Index i = 0; i < b; ++i) {
    const float soft_q = std::fmin(q1_next(i, 0), q2_next(i, 0)) - alpha * next_log_prob[i];
    y[i] = reward[i] + gamma * not_done[i] * soft_q;
  }
}

}  // namespace copac::rl
