// Soft Actor-Critic (Haarnoja et al. 2018) with Stable-Baselines3's defaults: squashed
// Gaussian actor, twin critics with Polyak-averaged targets, automatic entropy temperature,
// uniform replay. Actions are in [-1, 1]^act_dim; callers rescale to the task's bounds.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "base/settings_record.h"
#include "rl/actor_critic.h"
#include "rl/replay_buffer.h"

namespace copac::rl {

struct SacSettings {
  std::vector<int> hidden = {256, 256};  // hidden widths of the actor and of each critic
  float lr = 3e-4f;                      // Adam learning rate of actor, critics and temperature
  long buffer_size = 1000000;            // replay capacity (transitions)
  long learning_starts = 100;            // uniformly random actions for this many env steps
  int batch_size = 256;                  // minibatch size of every gradient step
  float tau = 0.005f;                    // Polyak coefficient of the target critics
  float gamma = 0.99f;                   // discount
  float init_alpha = 1.0f;               // initial entropy temperature
  bool auto_alpha = true;                // learn alpha towards target_entropy
  float target_entropy = 0.0f;           // used only if target_entropy_set; default -act_dim
  bool target_entropy_set = false;
  int gradient_steps = 1;  // gradient steps per env step
  // Polyak-average the targets on every n-th update only (updates 0, n, 2n, ...; SB3's and
  // mbrl-lib's target_update_interval). Like `threads`, not stored in checkpoints: a learner
  // restored from one keeps the interval it was constructed with.
  int target_update_interval = 1;
  uint64_t seed = 0;  // seeds network init, exploration and minibatches
  // 2 runs the twin critics and the two actor passes of an update on two cores, with bitwise the
  // results of 1. A property of the run, not of the learner: checkpoints do not store it.
  int threads = 1;
  void Validate() const;
  // The fields in order, for config files (base/settings_record.h).
  SettingsRecord Record() const;
};

struct SacUpdateStats {
  double critic_loss = 0;  // 0.5 * (MSE(Q1, y) + MSE(Q2, y)), as SB3 reports it
  double actor_loss = 0;   // mean(alpha * log_prob - min(Q1, Q2)(s, a_pi))
  double alpha = 0;        // temperature used in this step
  double entropy = 0;      // -mean(log_prob)
};

// The settings as stored in checkpoints.
void WriteSacSettings(nn::BinaryWriter& out, const SacSettings& settings);
SacSettings ReadSacSettings(nn::BinaryReader& in);

class Sac {
 public:
  Sac(int obs_dim, int act_dim, SacSettings settings);

  // One action in [-1, 1]^act_dim for one observation: tanh(mean) if deterministic, else a
  // sample. No heap allocation after the first call.
  void Act(const double* obs, bool deterministic, double* action);
  // Uniform in [-1, 1]^act_dim (the warm-up policy).
  void RandomAction(double* action);
  // Stores a transition; `action` in [-1, 1] units, `terminated` a true MDP end (not a timeout).
  void Observe(const double* obs, const double* action, double reward, const double* next_obs, bool terminated);
  // One gradient step on a minibatch (needs a non-empty buffer). Throws std::runtime_error if a
  // loss becomes non-finite, before the networks are changed by it.
  SacUpdateStats Update();

  // min(Q1, Q2)(obs, action) for a batch (B x obs_dim, B x act_dim in [-1, 1]).
  Vector QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action);

  const SacSettings& settings() const { return settings_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  double alpha() const { return nets_.alpha(); }
  float target_entropy() const { return target_entropy_; }
  long updates() const { return updates_; }
  const ReplayBuffer& buffer() const { return buffer_; }
  SquashedGaussianPolicy& actor() { return nets_.actor; }
  nn::Mlp& critic(int i) { return nets_.critic[i]; }
  nn::Mlp& target_critic(int i) { return nets_.target[i]; }
  Rng& rng() { return nets_.rng; }

  // Networks, optimiser moments, temperature, counters and RNG; the replay buffer if asked.
  void Serialize(nn::BinaryWriter& out, bool with_buffer) const;
  // Restores a learner saved with the same dimensions and hidden sizes; this learner's
  // settings (learning rate and the rest) stay as constructed.
  void Deserialize(nn::BinaryReader& in);

  // The learner alone as a checksummed file (for loops driven from Python).
  void Save(const std::string& path, bool with_buffer) const;
  void Load(const std::string& path);

 private:
  SacSettings settings_;
  int obs_dim_, act_dim_;
  float target_entropy_;
  ActorCritic nets_;  // networks, optimisers, temperature and the RNG
  ReplayBuffer buffer_;
  long updates_ = 0;

  // scratch, sized on first use
  Batch batch_;
  PolicySample next_sample_, pi_sample_, act_sample_;
  Matrix obs_row_, sa_, sa_pi_;
  std::array<Matrix, 2> grad_q_;
  Vector target_y_;
};

}  // namespace copac::rl
