// Offline CQL-SAC: SAC's squashed Gaussian actor, twin critics with Polyak targets and automatic
// entropy temperature, trained only on a fixed dataset, the critics with the CQL(H) penalty of
// cql_loss.h. Actions are in [-1, 1]^act_dim, like rl::Sac and the world critics.
//
// Per gradient step on a minibatch of B transitions: the SAC soft TD target
// y = r + gamma * not_done * (min Q'(s', a') - alpha log pi(a'|s')), a' ~ pi(s') (the soft backup
// of the world critics, so that an offline critic means what a world critic means); for the
// penalty, num_sampled actions per state from each of U[-1, 1]^A, pi(.|s) and pi(.|s'), all paired
// with s and weighted by their sampling density (the reference's "min_q_version 3"); then the
// temperature, the critics and the actor (mean(alpha log pi - min Q(s, a_pi)) with the updated
// critics). Each network's gradient is clipped to a global norm (torch's clip_grad_norm_) before
// its Adam step.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "base/settings_record.h"
#include "rl/actor_critic.h"
#include "rl/cql_loss.h"
#include "rl/replay_buffer.h"

namespace copac::rl {

struct CqlSettings {
  std::vector<int> hidden = {256, 256};  // hidden widths of the actor and of each critic
  float lr = 3e-4f;                      // Adam learning rate of actor, critics and temperature
  int batch_size = 512;
  float tau = 0.005f;  // Polyak coefficient of the target critics
  float gamma = 0.99f;
  float init_alpha = 1.0f;   // initial entropy temperature
  bool auto_alpha = true;    // learn alpha towards -act_dim
  float cql_weight = 1.0f;   // w of the penalty
  float temperature = 1.0f;  // T of the log-sum-exp
  int num_sampled = 10;      // actions per state from each of uniform, pi(s), pi(s')
  float grad_clip = 1.0f;    // global gradient-norm bound per network; 0 turns it off
  uint64_t seed = 0;         // network init and minibatches
  int threads = 1;           // 2 runs the twin critics on two cores, bitwise as 1
  void Validate() const;
  // The fields in order, for config files (base/settings_record.h).
  SettingsRecord Record() const;
};

struct CqlUpdateStats {
  double td_loss = 0;      // mean over the two critics of the mean squared TD error
  double logsumexp = 0;    // mean over the critics of T * mean logsumexp((Q - log mu) / T)
  double data_q = 0;       // mean over the critics of mean Q(s, a_data)
  double critic_loss = 0;  // mean over the critics of the whole loss
  double actor_loss = 0;
  double alpha = 0;
  double entropy = 0;  // -mean log pi(a_pi | s)
};

class Cql {
 public:
  Cql(int obs_dim, int act_dim, CqlSettings settings);

  // The dataset (n rows each; actions in [-1, 1] units; terminated: a true MDP end). Replaces any
  // earlier one. Throws std::invalid_argument on mismatched shapes, a non-finite value or an
  // action outside [-1, 1].
  void SetDataset(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action,
                  const Eigen::Ref<const Vector>& reward, const Eigen::Ref<const Matrix>& next_obs,
                  const std::vector<bool>& terminated);
  long dataset_size() const { return data_ ? data_->size() : 0; }

  // One gradient step (needs a dataset). Throws std::runtime_error if a loss is non-finite, before
  // any network changes.
  CqlUpdateStats Update();

  // min(Q1, Q2)(obs, action) for a batch.
  Vector QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action);
  // tanh(mean) for one observation.
  void Act(const double* obs, double* action);

  const CqlSettings& settings() const { return settings_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  double alpha() const { return nets_.alpha(); }
  long updates() const { return updates_; }
  SquashedGaussianPolicy& actor() { return nets_.actor; }
  nn::Mlp& critic(int i) { return nets_.critic[i]; }

 private:
  void SampleActions(const Matrix& obs, PolicySample& sample);

  CqlSettings settings_;
  int obs_dim_, act_dim_;
  float target_entropy_;
  ActorCritic nets_;  // networks, optimisers, temperature and the RNG
  std::unique_ptr<ReplayBuffer> data_;
  long updates_ = 0;

  // scratch, sized on first use
  Batch batch_;
  PolicySample next_sample_, pi_sample_, cql_s_sample_, cql_next_sample_;
  Matrix obs_rep_, next_rep_, sa_all_, sa_pi_;
  std::array<Matrix, 2> grad_q_;
  Vector log_density_, target_y_;
};

}  // namespace copac::rl
