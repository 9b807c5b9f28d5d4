#include "rl/offline_dataset.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rl/gaussian_policy.h"
#include "base/random.h"

namespace copac::rl {

RolloutDataset CollectRollouts(sim::Task& task, const nn::Mlp& actor, int episodes, bool sample_actions,
                               uint64_t seed) {
  const sim::TaskSpec& spec = task.spec();
  const int obs_dim = spec.obs_dim, act_dim = spec.act_dim;
  if (episodes < 1)
    throw std::invalid_argument("CollectRollouts: episodes should be >= 1, got " + std::to_string(episodes));
  if (actor.input_size() != obs_dim || actor.output_size() != 2 * act_dim) {
    throw std::invalid_argument("CollectRollouts: the actor maps " + std::to_string(actor.input_size()) + " -> " +
                                std::to_string(actor.output_size()) + "; task " + spec.id + " needs " +
                                std::to_string(obs_dim) + " -> " + std::to_string(2 * act_dim) + " ([mean, log_std])");
  }
  const long capacity = static_cast<long>(episodes) * spec.max_episode_steps;
  RolloutDataset d;
  d.obs.resize(capacity, obs_dim);
  d.action.resize(capacity, act_dim);
  d.reward.resize(capacity);
  d.next_obs.resize(capacity, obs_dim);
  d.terminated.reserve(capacity);
  d.truncated.reserve(capacity);
  Rng rng(seed);
  nn::MlpWorkspace ws;
  Matrix row(1, obs_dim);
  sim::Vec obs(obs_dim), next_obs(obs_dim), env_action(act_dim);
  std::vector<float> eps(act_dim);
  long n = 0;
  for (int e = 0; e < episodes; ++e) {
    task.Reset(rng(), obs);
    double total = 0.0;
    long length = 0;
    while (true) {
      row = obs.cast<float>().transpose();
      const Matrix& out = actor.Forward(row, ws);
      if (sample_actions) FillStandardNormal(rng, eps.data(), act_dim);
      for (int j = 0; j < act_dim; ++j) {
        float u = out(0, j);
        if (sample_actions) {
          const float log_std = std::fmin(std::fmax(out(0, act_dim + j), SquashedGaussianPolicy::kLogStdMin),
                                          SquashedGaussianPolicy::kLogStdMax);
          u += std::exp(log_std) * eps[j];
        }
        const float a = std::tanh(u);
        d.action(n, j) = a;
        env_action[j] = spec.act_low[j] + 0.5 * (static_cast<double>(a) + 1.0) * (spec.act_high[j] - spec.act_low[j]);
      }
      const sim::StepResult r = task.Step(env_action, next_obs);
      if (r.unstable) break;  // void step: MuJoCo reset its state
      d.obs.row(n) = obs.cast<float>().transpose();
      d.next_obs.row(n) = next_obs.cast<float>().transpose();
      d.reward[n] = static_cast<float>(r.reward);
      d.terminated.push_back(r.terminated);
      d.truncated.push_back(r.truncated && !r.terminated);
      total += r.reward;
      ++length;
      ++n;
      if (r.terminated || r.truncated) break;
      obs = next_obs;
    }
    d.episode_returns.push_back(total);
    d.episode_lengths.push_back(length);
  }
  d.obs.conservativeResize(n, obs_dim);
  d.action.conservativeResize(n, act_dim);
  d.reward.conservativeResize(n);
  d.next_obs.conservativeResize(n, obs_dim);
  return d;
}

}  // namespace copac::rl
