#include "copac/online_protocol.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac {

EpisodeResult RunEpisode(CoprocessorMdp& mdp, StimulationPolicy& policy, uint64_t seed, bool training) {
  const sim::TaskSpec& spec = mdp.task().spec();
  if (policy.stim_dim() != mdp.stim_dim() || policy.obs_dim() != spec.obs_dim) {
    throw std::invalid_argument("the policy maps " + std::to_string(policy.obs_dim()) + " observations to " +
                                std::to_string(policy.stim_dim()) + " stimulation channels; M-bar (" + spec.id +
                                ") has " + std::to_string(spec.obs_dim) + " and " + std::to_string(mdp.stim_dim()));
  }
  sim::Vec obs(spec.obs_dim), next(spec.obs_dim), action(spec.act_dim), stim(mdp.stim_dim()), applied(mdp.stim_dim());
  // what the electrodes record after the reset and after each step (docs/spec.md §11.5)
  brain::Brain& brain = mdp.brain().brain();
  sim::Vec recorded(brain.recorded_size());
  auto perceive = [&](const double* world_action, bool over) {
    if (recorded.size() > 0) brain.RecordedActivity(recorded.data());
    policy.Perceive(Percept{world_action, recorded.size() > 0 ? recorded.data() : nullptr,
                            static_cast<int>(recorded.size()), over});
  };
  EpisodeResult result;
  mdp.Reset(seed, obs);
  perceive(nullptr, false);
  while (true) {
    policy.Act(obs.data(), training, stim.data());
    const CoprocessorStep step = mdp.Step(stim, next, action, applied);
    if (step.result.unstable) {
      result.unstable = true;
      perceive(action.data(), true);
      break;
    }
    result.episode_return += step.result.reward;
    ++result.steps;
    if (training) {
      policy.Observe(Transition{obs.data(), applied.data(), action.data(), step.result.reward, next.data(),
                                step.result.terminated, step.result.truncated});
    }
    const bool over = step.result.terminated || step.result.truncated;
    perceive(action.data(), over);
    if (over) break;
    obs.swap(next);
  }
  result.envelope_events = mdp.envelope_events();
  if (training) policy.EndEpisode();
  return result;
}

Evaluation Evaluate(CoprocessorMdp& mdp, StimulationPolicy& policy, int episodes, uint64_t first_seed) {
  if (episodes < 1) throw std::invalid_argument("Evaluate needs at least one episode, got " + std::to_string(episodes));
  Evaluation e;
  for (int i = 0; i < episodes; ++i) e.returns.push_back(RunEpisode(mdp, policy, first_seed + i, false).episode_return);
  for (double r : e.returns) e.mean += r / episodes;
  for (double r : e.returns) e.std += (r - e.mean) * (r - e.mean) / episodes;
  e.std = std::sqrt(e.std);
  return e;
}

}  // namespace copac
