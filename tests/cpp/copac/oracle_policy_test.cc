#include "copac/oracle_policy.h"

#include <random>
#include <string>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/online_protocol.h"
#include "sim/registry.h"

namespace copac {
namespace {

nn::Mlp Packaged(const std::string& file) {
  return nn::Mlp::Load(std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/" + file);
}

// Pendulum's packaged world agent, its actor lesioned (p = 0.5, injury and stimulation seed 0)
struct InjuredPendulum {
  InjuredPendulum(double lesion = 0.5)
      : actor(Packaged("actor.mlp")), q1(Packaged("critic0.mlp")), q2(Packaged("critic1.mlp")) {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto b = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                               brain::MlpBrainSettings{lesion, 0, 2, 0});
    mdp = std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), safety::EnvelopeSettings{});
  }
  GreedyOraclePolicy Oracle(std::unique_ptr<StimSearch> search) {
    return GreedyOraclePolicy(*mdp->brain().brain().ResponseNetwork(), q1, q2, std::move(search));
  }
  nn::Mlp actor, q1, q2;
  std::unique_ptr<CoprocessorMdp> mdp;
};

TEST(GreedyOraclePolicy, RecoversAnInjuryTheElectrodesCanReach) {
  InjuredPendulum p;
  ZeroStimulation zero(3, 2);
  GreedyOraclePolicy oracle = p.Oracle(MakeOracleSearch(3, 2, 5.0));
  const double injured = Evaluate(*p.mdp, zero, 3, 1000).mean;
  InjuredPendulum healthy_world(0.0);
  const double healthy = Evaluate(*healthy_world.mdp, zero, 3, 1000).mean;
  const double bound = Evaluate(*p.mdp, oracle, 3, 1000).mean;
  ASSERT_GT(healthy, injured + 300);  // the lesion hurts
  EXPECT_GT(bound, injured + 0.8 * (healthy - injured)) << "healthy " << healthy << " injured " << injured;
}

// Above two channels the oracle cannot use the grid; its gradient search stands in for it because
// on the true brain at d = 2 it reaches the grid's objective on the states episodes visit.
TEST(GreedyOraclePolicy, GradientSearchMatchesTheGridOnTheTrueBrain) {
  InjuredPendulum p;
  GreedyOraclePolicy grid = p.Oracle(MakeOracleSearch(3, 2, 5.0));
  GreedyOraclePolicy gradient = p.Oracle(std::make_unique<GradientSearch>(3, 2, 5.0, OracleGradientSettings()));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5, 5);
  sim::Vec obs(3), next(3), action(1), applied(2), stim(2), c(2);
  int states = 0, matched = 0;
  for (uint64_t episode = 0; states < 300; ++episode) {
    p.mdp->Reset(episode, obs);
    for (int t = 0; t < 30 && states < 300; ++t, ++states) {
      grid.Act(obs.data(), false, c.data());
      gradient.Act(obs.data(), false, c.data());
      EXPECT_LE(c.cwiseAbs().maxCoeff(), 5.0);
      matched += gradient.last_value() >= grid.last_value() - 1e-3;
      stim << u(rng), u(rng);  // wander: random stimulation between decisions
      p.mdp->Step(stim, next, action, applied);
      obs.swap(next);
    }
  }
  EXPECT_GE(matched, 297);
}

TEST(GreedyOraclePolicy, RejectsAResponseThatDoesNotFitTheSearch) {
  InjuredPendulum p;
  EXPECT_THROW(
      GreedyOraclePolicy(*p.mdp->brain().brain().ResponseNetwork(), p.q1, p.q2, MakeStimSearch("grid", 3, 3, 5.0, 20)),
      std::invalid_argument);
  EXPECT_THROW(GreedyOraclePolicy(*p.mdp->brain().brain().ResponseNetwork(), p.q1, p.q2, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace copac
