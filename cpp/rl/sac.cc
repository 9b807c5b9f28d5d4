#include "rl/sac.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac::rl {

void SacSettings::Validate() const {
  const FieldCheck check("SacSettings");
  RequireActorCriticFields(check, *this);
  check.Require(buffer_size >= 1, "buffer_size", ">= 1", buffer_size);
  check.Require(learning_starts >= 0, "learning_starts", ">= 0", learning_starts);
  check.Require(!target_entropy_set || std::isfinite(target_entropy), "target_entropy", "finite", target_entropy);
  check.Require(gradient_steps >= 0, "gradient_steps", ">= 0", gradient_steps);
  check.Require(target_update_interval >= 1, "target_update_interval", ">= 1", target_update_interval);
  check.Require(threads == 1 || threads == 2, "threads", "1 or 2", threads);
}

SettingsRecord SacSettings::Record() const {
  SettingsRecord r;
  r.Add("hidden", hidden).Add("lr", lr).Add("buffer_size", buffer_size).Add("learning_starts", learning_starts);
  r.Add("batch_size", batch_size).Add("tau", tau).Add("gamma", gamma).Add("init_alpha", init_alpha);
  r.Add("auto_alpha", auto_alpha);
  if (target_entropy_set) {
    r.Add("target_entropy", target_entropy);
  } else {
    r.Add("target_entropy", "-act_dim");
  }
  r.Add("gradient_steps", gradient_steps).Add("seed", seed).Add("threads", threads);
  r.Add("target_update_interval", target_update_interval);
  return r;
}

Sac::Sac(int obs_dim, int act_dim, SacSettings settings)
    : settings_((settings.Validate(), std::move(settings))),
      obs_dim_(obs_dim),
      act_dim_(act_dim),
      target_entropy_(settings_.target_entropy_set ? settings_.target_entropy : -static_cast<float>(act_dim)),
      nets_(obs_dim, act_dim, settings_.hidden, settings_.lr, settings_.init_alpha, settings_.seed, settings_.threads),
      buffer_(settings_.buffer_size, obs_dim, act_dim) {}

void Sac::Act(const double* obs, bool deterministic, double* action) {
  if (deterministic) {
    nets_.ActMean(obs, action);
    return;
  }
  obs_row_.resize(1, obs_dim_);
  for (int j = 0; j < obs_dim_; ++j) obs_row_(0, j) = static_cast<float>(obs[j]);
  act_sample_.noise.resize(1, act_dim_);
  FillStandardNormal(nets_.rng, act_sample_.noise.data(), act_dim_);
  nets_.actor.Sample(obs_row_, act_sample_);
  for (int j = 0; j < act_dim_; ++j) action[j] = act_sample_.action(0, j);
}

void Sac::RandomAction(double* action) {
  for (int j = 0; j < act_dim_; ++j) action[j] = 2.0 * UniformFloat(nets_.rng) - 1.0;
}

void Sac::Observe(const double* obs, const double* action, double reward, const double* next_obs, bool terminated) {
  buffer_.Add(obs, action, reward, next_obs, terminated);
}

Vector Sac::QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action) {
  return nets_.QValue(obs, action);
}

SacUpdateStats Sac::Update() {
  const int b = settings_.batch_size;
  const float inv_b = 1.0f / static_cast<float>(b);
  Rng& rng = nets_.rng;
  buffer_.Sample(b, rng, batch_);
  const float alpha = std::exp(nets_.log_alpha[0]);
  SacUpdateStats stats;
  stats.alpha = alpha;
  // Work on index c touches only critic c, its target, Adam and workspaces (or one of the two
  // actor samples), so the twin worker may run both indices at once; everything else stays serial.

  // a' ~ pi(s') for the target, and a_pi ~ pi(s) with the actor as it is now (its workspace is
  // kept for the actor's backward). Both noises are drawn first, in this order.
  next_sample_.noise.resize(b, act_dim_);
  FillStandardNormal(rng, next_sample_.noise.data(), next_sample_.noise.size());
  pi_sample_.noise.resize(b, act_dim_);
  FillStandardNormal(rng, pi_sample_.noise.data(), pi_sample_.noise.size());
  nets_.twin->Run([&](int i) {
    if (i == 0)
      nets_.actor.Sample(batch_.next_obs, next_sample_);
    else
      nets_.actor.Sample(batch_.obs, pi_sample_);
  });
  stats.entropy = -pi_sample_.log_prob.mean();

  // the soft TD target y, and Q_c(s, a)
  nets_.FillCriticInput(batch_.obs, batch_.action, sa_);
  const Matrix* q[2];
  nets_.EvaluateCritics(batch_, next_sample_, sa_, alpha, settings_.gamma, target_y_, q);

  // critic losses and gradients, checked before any parameter moves
  double critic_loss = 0.0;
  for (int c = 0; c < 2; ++c) {
    grad_q_[c].resize(b, 1);
    for (int i = 0; i < b; ++i) {
      const float err = (*q[c])(i, 0) - target_y_[i];
      critic_loss += 0.5 * err * err * inv_b;
      grad_q_[c](i, 0) = err * inv_b;  // d/dQ of 0.5 * mean(err^2)
    }
  }
  stats.critic_loss = critic_loss;
  if (!std::isfinite(critic_loss) || !std::isfinite(stats.entropy)) {
    throw std::runtime_error("SAC update " + std::to_string(updates_) + ": non-finite critic loss (" +
                             std::to_string(critic_loss) + ") or entropy; the networks were not changed");
  }

  if (settings_.auto_alpha) nets_.StepTemperature(pi_sample_.log_prob, target_entropy_);
  // critic steps, then the actor with the updated critics (SAC clips no gradient)
  nets_.FillCriticInput(batch_.obs, pi_sample_.action, sa_pi_);
  const Matrix* q_pi[2];
  nets_.StepCritics(grad_q_, /*grad_clip=*/0.0f, sa_pi_, q_pi);
  stats.actor_loss = nets_.StepActor(q_pi, pi_sample_, alpha, /*grad_clip=*/0.0f);

  // Polyak averaging of the targets (on every update with the default interval of 1)
  if (updates_ % settings_.target_update_interval == 0) nets_.UpdateTargets(settings_.tau);
  ++updates_;
  return stats;
}

void WriteSacSettings(nn::BinaryWriter& out, const SacSettings& s) {
  out.WriteU32(static_cast<uint32_t>(s.hidden.size()));
  for (int h : s.hidden) out.WriteI32(h);
  out.WriteF64(s.lr);
  out.WriteU64(static_cast<uint64_t>(s.buffer_size));
  out.WriteU64(static_cast<uint64_t>(s.learning_starts));
  out.WriteI32(s.batch_size);
  out.WriteF64(s.tau);
  out.WriteF64(s.gamma);
  out.WriteF64(s.init_alpha);
  out.WriteU32(s.auto_alpha);
  out.WriteF64(s.target_entropy);
  out.WriteU32(s.target_entropy_set);
  out.WriteI32(s.gradient_steps);
  out.WriteU64(s.seed);
}

SacSettings ReadSacSettings(nn::BinaryReader& in) {
  SacSettings s;
  const uint32_t layers = in.ReadU32();
  if (layers > 64) throw std::runtime_error(in.context() + ": implausible hidden layer count");
  s.hidden.clear();
  for (uint32_t i = 0; i < layers; ++i) s.hidden.push_back(in.ReadI32());
  s.lr = static_cast<float>(in.ReadF64());
  s.buffer_size = static_cast<long>(in.ReadU64());
  s.learning_starts = static_cast<long>(in.ReadU64());
  s.batch_size = in.ReadI32();
  s.tau = static_cast<float>(in.ReadF64());
  s.gamma = static_cast<float>(in.ReadF64());
  s.init_alpha = static_cast<float>(in.ReadF64());
  s.auto_alpha = in.ReadU32() != 0;
  s.target_entropy = static_cast<float>(in.ReadF64());
  s.target_entropy_set = in.ReadU32() != 0;
  s.gradient_steps = in.ReadI32();
  s.seed = in.ReadU64();
  try {
    s.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(in.context() + ": " + e.what());
  }
  return s;
}

namespace {
void ReadParameters(nn::BinaryReader& in, nn::Mlp& into) {
  nn::Mlp loaded = nn::Mlp::Deserialize(in);
  if (loaded.settings().sizes != into.settings().sizes) {
    throw std::runtime_error(in.context() + ": a saved network's layer sizes differ from this learner's");
  }
  into.SetParameters(loaded.parameters());
}
}  // namespace

void Sac::Serialize(nn::BinaryWriter& out, bool with_buffer) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(act_dim_);
  WriteSacSettings(out, settings_);
  nets_.actor.net().Serialize(out);
  for (int c = 0; c < 2; ++c) {
    nets_.critic[c].Serialize(out);
    nets_.target[c].Serialize(out);
  }
  nets_.actor_adam.Serialize(out);
  for (int c = 0; c < 2; ++c) nets_.critic_adam[c].Serialize(out);
  out.WriteF64(nets_.log_alpha[0]);
  nets_.alpha_adam.Serialize(out);
  out.WriteU64(static_cast<uint64_t>(updates_));
  out.WriteString(SaveRng(nets_.rng));
  out.WriteU32(with_buffer ? 1 : 0);
  if (with_buffer) buffer_.Serialize(out);
}

void Sac::Deserialize(nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), act_dim = in.ReadI32();
  const SacSettings saved = ReadSacSettings(in);
  if (obs_dim != obs_dim_ || act_dim != act_dim_ || saved.hidden != settings_.hidden) {
    throw std::runtime_error(in.context() + ": saved SAC learner has obs_dim " + std::to_string(obs_dim) +
                             ", act_dim " + std::to_string(act_dim) +
                             " or hidden sizes that differ from this learner's");
  }
  ReadParameters(in, nets_.actor.net());
  for (int c = 0; c < 2; ++c) {
    ReadParameters(in, nets_.critic[c]);
    ReadParameters(in, nets_.target[c]);
  }
  nets_.actor_adam.Deserialize(in);
  for (int c = 0; c < 2; ++c) nets_.critic_adam[c].Deserialize(in);
  const double log_alpha = in.ReadF64();
  if (!(std::abs(log_alpha) <= 80.0)) {  // alpha = exp(log_alpha) finite and nonzero in float
    throw std::runtime_error(in.context() + ": log_alpha should be in [-80, 80], got " + std::to_string(log_alpha));
  }
  nets_.log_alpha[0] = static_cast<float>(log_alpha);
  nets_.alpha_adam.Deserialize(in);
  const uint64_t updates = in.ReadU64();
  if (updates > (1ULL << 53)) {
    throw std::runtime_error(in.context() + ": update count should be in [0, 2^53], got " + std::to_string(updates));
  }
  updates_ = static_cast<long>(updates);
  nets_.rng = LoadRng(in.ReadString(), in.context());
  if (in.ReadU32() != 0) buffer_.Deserialize(in);
}

namespace {
constexpr char kLearnerMagic[9] = "COPACLRN";
constexpr uint32_t kLearnerVersion = 1;
}  // namespace

void Sac::Save(const std::string& path, bool with_buffer) const {
  nn::BinaryWriter out;
  Serialize(out, with_buffer);
  nn::WriteChecksummedFile(path, kLearnerMagic, kLearnerVersion, out.bytes());
}

void Sac::Load(const std::string& path) {
  uint32_t version = 0;
  nn::BinaryReader in(nn::ReadChecksummedFile(path, kLearnerMagic, kLearnerVersion, &version),
                      "SAC learner file '" + path + "'");
  Deserialize(in);
  in.ExpectEnd();
}

}  // namespace copac::rl
