#include "rl/cql.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac::rl {

void CqlSettings::Validate() const {
  const FieldCheck check("CqlSettings");
  RequireActorCriticFields(check, *this);
  check.Require(std::isfinite(cql_weight) && cql_weight >= 0, "cql_weight", ">= 0", cql_weight);
  check.Require(std::isfinite(temperature) && temperature > 0, "temperature", "positive and finite", temperature);
  check.Require(num_sampled >= 1, "num_sampled", ">= 1", num_sampled);
  check.Require(std::isfinite(grad_clip) && grad_clip >= 0, "grad_clip", ">= 0", grad_clip);
  check.Require(threads == 1 || threads == 2, "threads", "1 or 2", threads);
}

SettingsRecord CqlSettings::Record() const {
  SettingsRecord r;
  r.Add("hidden", hidden).Add("lr", lr).Add("batch_size", batch_size).Add("tau", tau).Add("gamma", gamma);
  r.Add("init_alpha", init_alpha).Add("auto_alpha", auto_alpha).Add("target_entropy", "-act_dim");
  r.Add("cql_weight", cql_weight).Add("temperature", temperature).Add("num_sampled", num_sampled);
  r.Add("grad_clip", grad_clip).Add("seed", seed).Add("threads", threads);
  return r;
}

Cql::Cql(int obs_dim, int act_dim, CqlSettings settings)
    : settings_((settings.Validate(), std::move(settings))),
      obs_dim_(obs_dim),
      act_dim_(act_dim),
      target_entropy_(-static_cast<float>(act_dim)),
      nets_(obs_dim, act_dim, settings_.hidden, settings_.lr, settings_.init_alpha, settings_.seed, settings_.threads) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("Cql: obs_dim and act_dim should be positive, got " + std::to_string(obs_dim) +
                                " and " + std::to_string(act_dim));
  }
}

void Cql::SetDataset(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action,
                     const Eigen::Ref<const Vector>& reward, const Eigen::Ref<const Matrix>& next_obs,
                     const std::vector<bool>& terminated) {
  const long n = obs.rows();
  auto shape = [](const std::string& what, long rows, long cols, long want_rows, long want_cols) {
    if (rows != want_rows || cols != want_cols) {
      throw std::invalid_argument("Cql dataset: " + what + " should be " + std::to_string(want_rows) + " x " +
                                  std::to_string(want_cols) + ", got " + std::to_string(rows) + " x " +
                                  std::to_string(cols));
    }
  };
  if (n <= 0) throw std::invalid_argument("Cql dataset: obs has no rows");
  shape("obs", obs.rows(), obs.cols(), n, obs_dim_);
  shape("action", action.rows(), action.cols(), n, act_dim_);
  shape("reward", reward.size(), 1, n, 1);
  shape("next_obs", next_obs.rows(), next_obs.cols(), n, obs_dim_);
  shape("terminated", static_cast<long>(terminated.size()), 1, n, 1);
  if (!obs.allFinite() || !next_obs.allFinite() || !reward.allFinite() || !action.allFinite()) {
    throw std::invalid_argument("Cql dataset: obs, action, reward and next_obs should be finite");
  }
  if (action.size() > 0 && action.cwiseAbs().maxCoeff() > 1.0f) {
    throw std::invalid_argument("Cql dataset: actions should be in [-1, 1] units, got |a| up to " +
                                std::to_string(action.cwiseAbs().maxCoeff()));
  }
  data_ = std::make_unique<ReplayBuffer>(n, obs_dim_, act_dim_);
  std::vector<double> o(obs_dim_), a(act_dim_), o2(obs_dim_);
  for (long i = 0; i < n; ++i) {
    for (int j = 0; j < obs_dim_; ++j) {
      o[j] = obs(i, j);
      o2[j] = next_obs(i, j);
    }
    for (int j = 0; j < act_dim_; ++j) a[j] = action(i, j);
    data_->Add(o.data(), a.data(), reward[i], o2.data(), terminated[i]);
  }
}

void Cql::SampleActions(const Matrix& obs, PolicySample& sample) {
  sample.noise.resize(obs.rows(), act_dim_);
  FillStandardNormal(nets_.rng, sample.noise.data(), sample.noise.size());
  nets_.actor.Sample(obs, sample);
}

CqlUpdateStats Cql::Update() {
  if (!data_) throw std::logic_error("Cql::Update needs a dataset (SetDataset)");
  const int b = settings_.batch_size;
  const int n = settings_.num_sampled;
  const int in = obs_dim_ + act_dim_;
  data_->Sample(b, nets_.rng, batch_);
  const float alpha = std::exp(nets_.log_alpha[0]);
  CqlUpdateStats stats;
  stats.alpha = alpha;

  // the policy's actions: a' ~ pi(s') for the target, a_pi ~ pi(s) for the actor, and n per state
  // from pi(s) and from pi(s') for the penalty (noise drawn in this order, then uniform actions)
  obs_rep_.resize(static_cast<long>(n) * b, obs_dim_);
  next_rep_.resize(static_cast<long>(n) * b, obs_dim_);
  for (int k = 0; k < n; ++k) {
    obs_rep_.middleRows(static_cast<long>(k) * b, b) = batch_.obs;
    next_rep_.middleRows(static_cast<long>(k) * b, b) = batch_.next_obs;
  }
  SampleActions(batch_.next_obs, next_sample_);
  SampleActions(batch_.obs, pi_sample_);
  SampleActions(obs_rep_, cql_s_sample_);
  SampleActions(next_rep_, cql_next_sample_);
  stats.entropy = -pi_sample_.log_prob.mean();

  // critic input: [s, a_data]; n blocks [s, uniform]; n blocks [s, pi(s)]; n blocks [s, pi(s')]
  const long nb = static_cast<long>(n) * b;
  sa_all_.resize(b + 3 * nb, in);
  sa_all_.topLeftCorner(b, obs_dim_) = batch_.obs;
  sa_all_.topRightCorner(b, act_dim_) = batch_.action;
  for (int kind = 0; kind < 3; ++kind) sa_all_.block(b + kind * nb, 0, nb, obs_dim_) = obs_rep_;
  auto uniform = sa_all_.block(b, obs_dim_, nb, act_dim_);
  for (long i = 0; i < nb; ++i) {
    for (int j = 0; j < act_dim_; ++j) uniform(i, j) = 2.0f * UniformFloat(nets_.rng) - 1.0f;
  }
  sa_all_.block(b + nb, obs_dim_, nb, act_dim_) = cql_s_sample_.action;
  sa_all_.block(b + 2 * nb, obs_dim_, nb, act_dim_) = cql_next_sample_.action;
  log_density_.resize(3 * nb);
  log_density_.head(nb).setConstant(static_cast<float>(act_dim_ * std::log(0.5)));
  log_density_.segment(nb, nb) = cql_s_sample_.log_prob;
  log_density_.tail(nb) = cql_next_sample_.log_prob;

  const Matrix* q[2];
  nets_.EvaluateCritics(batch_, next_sample_, sa_all_, alpha, settings_.gamma, target_y_, q);
  CqlLossTerms terms[2];
  nets_.twin->Run([&](int c) {
    terms[c] = CqlCriticLoss(*q[c], log_density_, target_y_, settings_.cql_weight, settings_.temperature, grad_q_[c]);
  });
  stats.td_loss = 0.5 * (terms[0].td + terms[1].td);
  stats.logsumexp = 0.5 * (terms[0].logsumexp + terms[1].logsumexp);
  stats.data_q = 0.5 * (terms[0].data_q + terms[1].data_q);
  stats.critic_loss = 0.5 * (terms[0].total + terms[1].total);
  if (!std::isfinite(stats.critic_loss) || !std::isfinite(stats.entropy)) {
    throw std::runtime_error("CQL update " + std::to_string(updates_) + ": non-finite critic loss (" +
                             std::to_string(stats.critic_loss) + ") or entropy; the networks were not changed");
  }

  if (settings_.auto_alpha) nets_.StepTemperature(pi_sample_.log_prob, target_entropy_);
  // critic steps, then the actor with the updated critics
  nets_.FillCriticInput(batch_.obs, pi_sample_.action, sa_pi_);
  const Matrix* q_pi[2];
  nets_.StepCritics(grad_q_, settings_.grad_clip, sa_pi_, q_pi);
  stats.actor_loss = nets_.StepActor(q_pi, pi_sample_, alpha, settings_.grad_clip);
  nets_.UpdateTargets(settings_.tau);
  ++updates_;
  return stats;
}

Vector Cql::QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action) {
  return nets_.QValue(obs, action);
}

void Cql::Act(const double* obs, double* action) { nets_.ActMean(obs, action); }

}  // namespace copac::rl
