#include "rl/actor_critic.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "rl/critic.h"

namespace copac::rl {

double ClipGradientNorm(Eigen::Ref<Vector> g, float max_norm) {
  const double norm = g.cast<double>().norm();
  if (max_norm > 0 && norm > max_norm) g *= static_cast<float>(max_norm / (norm + 1e-6));
  return norm;
}

namespace {
// An Adam step of `net` on its gradients, clipped into `scratch` first when grad_clip > 0 (a
// norm bound of 0 would leave them as they are, so they are then used in place).
void StepNetwork(nn::Adam& adam, Eigen::Ref<Vector> params, const Vector& grads, float grad_clip, Vector& scratch) {
  if (grad_clip > 0) {
    scratch = grads;
    ClipGradientNorm(scratch, grad_clip);
    adam.Step(params, scratch);
  } else {
    adam.Step(params, grads);
  }
}
}  // namespace

ActorCritic::ActorCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, float lr, float init_alpha,
                         uint64_t seed, int threads)
    : obs_dim(obs_dim),
      act_dim(act_dim),
      rng(seed),
      actor(obs_dim, act_dim, hidden),
      critic{NewCritic(obs_dim, act_dim, hidden, rng), NewCritic(obs_dim, act_dim, hidden, rng)},
      target{critic[0], critic[1]},
      actor_adam(nn::AdamSettings{lr}, actor.net().parameters().size()),
      critic_adam{nn::Adam(nn::AdamSettings{lr}, critic[0].parameters().size()),
                  nn::Adam(nn::AdamSettings{lr}, critic[1].parameters().size())},
      log_alpha(Vector::Constant(1, std::log(init_alpha))),
      alpha_adam(nn::AdamSettings{lr}, 1),
      twin(std::make_unique<TwinWorker>(threads == 2)) {
  std::mt19937_64 engine(rng());
  actor.net().InitUniform(engine);
}

double ActorCritic::alpha() const { return std::exp(static_cast<double>(log_alpha[0])); }

Vector ActorCritic::QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action) {
  if (obs.cols() != obs_dim || action.cols() != act_dim || obs.rows() != action.rows()) {
    throw std::invalid_argument("QValue expects obs (B x " + std::to_string(obs_dim) + ") and action (B x " +
                                std::to_string(act_dim) + ")");
  }
  Matrix sa(obs.rows(), obs_dim + act_dim);
  sa << obs, action;
  nn::MlpWorkspace q_ws;
  Vector q = critic[0].Forward(sa, q_ws).col(0);
  return q.cwiseMin(critic[1].Forward(sa, q_ws).col(0));
}

void ActorCritic::ActMean(const double* obs, double* action) {
  obs_row_.resize(1, obs_dim);
  for (int j = 0; j < obs_dim; ++j) obs_row_(0, j) = static_cast<float>(obs[j]);
  actor.Mean(obs_row_, act_ws_, act_row_);
  for (int j = 0; j < act_dim; ++j) action[j] = act_row_(0, j);
}

void ActorCritic::FillCriticInput(const Matrix& obs, const Matrix& action, Matrix& out) const {
  out.resize(obs.rows(), obs_dim + act_dim);
  out.leftCols(obs_dim) = obs;
  out.rightCols(act_dim) = action;
}

void ActorCritic::EvaluateCritics(const Batch& batch, const PolicySample& next_sample, const Matrix& sa, float alpha,
                                  float gamma, Vector& target_y, const Matrix* q[2]) {
  FillCriticInput(batch.next_obs, next_sample.action, sa_next_);
  const Matrix* q_next[2];
  twin->Run([&](int c) {
    q_next[c] = &target[c].Forward(sa_next_, target_ws[c]);
    q[c] = &critic[c].Forward(sa, ws[c]);
  });
  SoftTdTarget(*q_next[0], *q_next[1], next_sample.log_prob, batch.reward, batch.not_done, alpha, gamma, target_y);
}

void ActorCritic::StepTemperature(const Vector& log_prob, float target_entropy) {
  alpha_grad_.resize(1);
  alpha_grad_[0] = -(log_prob.array() + target_entropy).mean();
  alpha_adam.Step(log_alpha, alpha_grad_);
}

void ActorCritic::StepCritics(const std::array<Matrix, 2>& grad_q, float grad_clip, const Matrix& sa_pi,
                              const Matrix* q_pi[2]) {
  twin->Run([&](int c) {
    critic[c].Backward(grad_q[c], ws[c], /*input_grad=*/false);
    StepNetwork(critic_adam[c], critic[c].parameters(), critic[c].gradients(), grad_clip, clipped_[c]);
    q_pi[c] = &critic[c].Forward(sa_pi, pi_ws[c]);
  });
}

double ActorCritic::StepActor(const Matrix* const q_pi[2], PolicySample& pi_sample, float alpha, float grad_clip) {
  const long b = pi_sample.action.rows();
  const float inv_b = 1.0f / static_cast<float>(b);
  const double loss = TwinMinActorLoss(*q_pi[0], *q_pi[1], pi_sample.log_prob, alpha, grad_pi_[0], grad_pi_[1]);
  const Matrix* dsa[2];
  twin->Run([&](int c) { dsa[c] = &critic[c].InputGradient(grad_pi_[c], pi_ws[c]); });
  grad_action_ = dsa[0]->rightCols(act_dim);
  grad_action_ += dsa[1]->rightCols(act_dim);
  grad_log_prob_.setConstant(b, alpha * inv_b);
  actor.Backward(grad_action_, grad_log_prob_, pi_sample);
  StepNetwork(actor_adam, actor.net().parameters(), actor.net().gradients(), grad_clip, actor_clipped_);
  return loss;
}

void ActorCritic::UpdateTargets(float tau) {
  twin->Run(
      [&](int c) { target[c].parameters() = (1.0f - tau) * target[c].parameters() + tau * critic[c].parameters(); });
}

}  // namespace copac::rl
