// How Q calibration changes the world critic during a CopAC run (the README's finding on the
// calibration schedule): Pendulum-v1, MLP brain, lesion 0.5, d = 2. After each online episode it
// prints the evaluation return (10 episodes) and, over 400 random states, the mean change of
// min(Q1, Q2) at the agent's action and at a random action, and the gap between the two under
// the world critic and under the calibrated one.
//   build/cpp/bench/calibration_probe [seed] [fit_period]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "brain/mlp_brain.h"
#include "copac/copac_agent.h"
#include "copac/online_protocol.h"
#include "sim/registry.h"

using namespace copac;

namespace {

double MinQ(const nn::Mlp& q1, const nn::Mlp& q2, const double* obs, double action) {
  nn::Matrix x(1, 4);
  x << static_cast<float>(obs[0]), static_cast<float>(obs[1]), static_cast<float>(obs[2]), static_cast<float>(action);
  nn::MlpWorkspace w1, w2;
  return std::fmin(q1.Forward(x, w1)(0, 0), q2.Forward(x, w2)(0, 0));
}

}  // namespace

int main(int argc, char** argv) {
  const uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  const std::string world = std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/";
  const nn::Mlp actor = nn::Mlp::Load(world + "actor.mlp"), q1 = nn::Mlp::Load(world + "critic0.mlp"),
                q2 = nn::Mlp::Load(world + "critic1.mlp");
  auto mdp = [&] {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto brain = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                                   brain::MlpBrainSettings{0.5, seed, 2, seed});
    return std::make_unique<CoprocessorMdp>(std::move(task), std::move(brain), safety::EnvelopeSettings{});
  };
  auto train = mdp(), test = mdp();
  CopacSettings settings;
  if (argc > 2) settings.calibration.fit_period = std::atoi(argv[2]);
  CopacAgent agent(train->task().spec(), 2, q1, q2, sim::MakeTask("Pendulum-v1", ""), safety::EnvelopeSettings{},
                   settings, seed);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(-1, 1), angle(-M_PI, M_PI), speed(-4, 4);
  std::printf("seed %llu, fit period %d\n", static_cast<unsigned long long>(seed), settings.calibration.fit_period);
  for (int e = 1; e <= 25; ++e) {
    RunEpisode(*train, agent, seed * 1000 + e, true);
    const int n = 400;
    double at_policy = 0, at_random = 0, gap_world = 0, gap_calibrated = 0;
    for (int i = 0; i < n; ++i) {
      const double th = angle(rng), obs[3] = {std::cos(th), std::sin(th), speed(rng)};
      double c[2], a[1];
      agent.Act(obs, false, c);
      agent.brain_model().PredictUnit(obs, c, a);
      const double random_a = unit(rng);
      const nn::Mlp &k1 = agent.critic(0), &k2 = agent.critic(1);
      at_policy += MinQ(k1, k2, obs, a[0]) - MinQ(q1, q2, obs, a[0]);
      at_random += MinQ(k1, k2, obs, random_a) - MinQ(q1, q2, obs, random_a);
      gap_world += MinQ(q1, q2, obs, a[0]) - MinQ(q1, q2, obs, random_a);
      gap_calibrated += MinQ(k1, k2, obs, a[0]) - MinQ(k1, k2, obs, random_a);
    }
    std::printf(
        "episode %2d  eval %8.1f  dQ at agent's action %6.2f  at random action %6.2f  "
        "Q(agent) - Q(random): world %5.2f calibrated %5.2f\n",
        e, Evaluate(*test, agent, 10, 100000).mean, at_policy / n, at_random / n, gap_world / n, gap_calibrated / n);
  }
}
