#include "rl/critic.h"

namespace copac::rl {

nn::Mlp NewCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, Rng& rng) {
  nn::Mlp net(nn::StackedMlp(obs_dim + act_dim, hidden, 1, nn::Activation::kRelu, nn::Activation::kIdentity));
  std::mt19937_64 engine(rng());
  net.InitUniform(engine);
  return net;
}

}  // namespace copac::rl
