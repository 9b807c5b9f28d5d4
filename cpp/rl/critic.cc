#include "rl/critic.h"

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

}  // namespace copac::rl
