#include "rl/sac_trainer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace copac::rl {
namespace {

constexpr char kMagic[9] = "COPACSAC";
constexpr uint32_t kVersion = 1;
// separates the episode-seed stream from the learner's stream for the same seed
constexpr uint64_t kEpisodeStream = 0x9E3779B97F4A7C15ull;

}  // namespace

SacTrainer::SacTrainer(std::unique_ptr<sim::Task> task, SacSettings settings)
    : task_(std::move(task)),
      sac_(task_->spec().obs_dim, task_->spec().act_dim, settings),
      episode_rng_(settings.seed ^ kEpisodeStream),
      obs_(task_->spec().obs_dim),
      next_obs_(task_->spec().obs_dim),
      action_(task_->spec().act_dim),
      task_action_(task_->spec().act_dim) {}

void SacTrainer::ToTaskAction(const double* unit, double* task_action) const {
  const sim::TaskSpec& spec = task_->spec();
  for (int j = 0; j < spec.act_dim; ++j) {
    task_action[j] = spec.act_low[j] + 0.5 * (unit[j] + 1.0) * (spec.act_high[j] - spec.act_low[j]);
  }
}

TrainerChunk SacTrainer::Run(long steps) {
  TrainerChunk chunk;
  const SacSettings& s = sac_.settings();
  for (long step = 0; step < steps; ++step) {
    if (needs_reset_) {
      task_->Reset(episode_rng_(), obs_);
      needs_reset_ = false;
      episode_return_ = 0.0;
      episode_length_ = 0;
    }
    if (env_steps_ < s.learning_starts) {
      sac_.RandomAction(action_.data());
    } else {
      sac_.Act(obs_.data(), false, action_.data());
    }
    ToTaskAction(action_.data(), task_action_.data());
    const sim::StepResult r = task_->Step(task_action_, next_obs_);
    if (!std::isfinite(r.reward) || !next_obs_.allFinite()) {
      throw std::runtime_error(task_->spec().id + " returned a non-finite " +
                               (std::isfinite(r.reward) ? "observation" : "reward") + " at env step " +
                               std::to_string(env_steps_) + "; training stopped before storing it");
    }
    // an unstable step is void (MuJoCo reset the state): end the episode, learn nothing from it
    if (!r.unstable) sac_.Observe(obs_.data(), action_.data(), r.reward, next_obs_.data(), r.terminated);
    ++env_steps_;
    episode_return_ += r.reward;
    ++episode_length_;
    if (r.terminated || r.truncated) {
      chunk.episode_returns.push_back(episode_return_);
      chunk.episode_lengths.push_back(episode_length_);
      chunk.episode_end_steps.push_back(env_steps_);
      ++episodes_;
      needs_reset_ = true;
    } else {
      obs_ = next_obs_;
    }
    if (env_steps_ > s.learning_starts) {
      for (int g = 0; g < s.gradient_steps; ++g) {
        const SacUpdateStats u = sac_.Update();
        chunk.critic_loss += u.critic_loss;
        chunk.actor_loss += u.actor_loss;
        chunk.alpha += u.alpha;
        chunk.entropy += u.entropy;
        ++chunk.updates;
      }
    }
  }
  if (chunk.updates > 0) {
    const double n = static_cast<double>(chunk.updates);
    chunk.critic_loss /= n;
    chunk.actor_loss /= n;
    chunk.alpha /= n;
    chunk.entropy /= n;
  }
  chunk.env_steps = env_steps_;
  return chunk;
}

std::vector<double> SacTrainer::Evaluate(sim::Task& task, int episodes, uint64_t seed) {
  const sim::TaskSpec& spec = task.spec();
  if (spec.obs_dim != sac_.obs_dim() || spec.act_dim != sac_.act_dim()) {
    throw std::invalid_argument("Evaluate: task " + spec.id + " has other dimensions than the learner's");
  }
  sim::Vec obs(spec.obs_dim), unit(spec.act_dim), action(spec.act_dim);
  Rng seeds(seed);
  std::vector<double> returns;
  for (int e = 0; e < episodes; ++e) {
    task.Reset(seeds(), obs);
    double total = 0.0;
    for (;;) {
      sac_.Act(obs.data(), true, unit.data());
      ToTaskAction(unit.data(), action.data());
      const sim::StepResult r = task.Step(action, obs);
      total += r.reward;
      if (r.terminated || r.truncated) break;
    }
    returns.push_back(total);
  }
  return returns;
}

void SacTrainer::Save(const std::string& path, bool with_buffer) const {
  nn::BinaryWriter out;
  out.WriteString(task_->spec().id);
  WriteSacSettings(out, sac_.settings());
  sac_.Serialize(out, with_buffer);
  out.WriteString(SaveRng(episode_rng_));
  out.WriteU64(static_cast<uint64_t>(env_steps_));
  out.WriteU64(static_cast<uint64_t>(episodes_));
  out.WriteU32(needs_reset_ ? 1 : 0);
  out.WriteF64(episode_return_);
  out.WriteU64(static_cast<uint64_t>(episode_length_));
  out.WriteDoubles(obs_.data(), obs_.size());
  task_->SaveState(out);
  nn::WriteChecksummedFile(path, kMagic, kVersion, out.bytes());
}

std::unique_ptr<SacTrainer> SacTrainer::Load(const std::string& path, std::unique_ptr<sim::Task> task,
                                             const ResumeOptions& options) {
  uint32_t version = 0;
  nn::BinaryReader in(nn::ReadChecksummedFile(path, kMagic, kVersion, &version), "SAC checkpoint '" + path + "'");
  return Restore(in, std::move(task), options);
}

namespace {
// A checkpoint asks for a replay buffer of its own capacity; 4 GiB holds the paper's 10^6
// transitions of the largest task (myoHandReach) four times over.
constexpr long long kMaxCheckpointBufferBytes = 4LL << 30;

// The settings come from the file: before a learner of that size is built, its networks must be
// within the MLP bounds and their parameters (which the checkpoint stores: actor, two critics,
// two targets and the Adam moments of actor and critics) present in the bytes left, and the
// replay buffer the file asks for must be of a sane size.
void CheckCheckpointSizes(const nn::BinaryReader& in, const SacSettings& s, int obs_dim, int act_dim) {
  long long actor = 0, critic = 0;
  try {
    // Validate bounds every width before the parameter count is formed
    const nn::MlpSettings actor_settings =
        nn::StackedMlp(obs_dim, s.hidden, 2 * act_dim, nn::Activation::kRelu, nn::Activation::kIdentity);
    const nn::MlpSettings critic_settings =
        nn::StackedMlp(obs_dim + act_dim, s.hidden, 1, nn::Activation::kRelu, nn::Activation::kIdentity);
    actor_settings.Validate();
    critic_settings.Validate();
    actor = actor_settings.ParameterCount();
    critic = critic_settings.ParameterCount();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(in.context() + ": the saved hidden sizes make networks out of bounds: " + e.what());
  }
  const long long floats = 3 * actor + 8 * critic;  // actor + its moments, 4 critics + their moments
  if (static_cast<unsigned long long>(floats) * sizeof(float) > in.remaining()) {
    throw std::runtime_error(in.context() + ": truncated: the saved hidden sizes need " +
                             std::to_string(floats * sizeof(float)) + " bytes of network parameters, " +
                             std::to_string(in.remaining()) + " remain");
  }
  const long long row_bytes = sizeof(float) * (2LL * obs_dim + act_dim + 2);
  if (s.buffer_size > kMaxCheckpointBufferBytes / row_bytes) {
    throw std::runtime_error(in.context() + ": buffer_size should be at most " +
                             std::to_string(kMaxCheckpointBufferBytes / row_bytes) + " transitions (" +
                             std::to_string(kMaxCheckpointBufferBytes >> 30) + " GiB) for this task, got " +
                             std::to_string(s.buffer_size));
  }
}
}  // namespace

std::unique_ptr<SacTrainer> SacTrainer::Restore(nn::BinaryReader& in, std::unique_ptr<sim::Task> task,
                                                const ResumeOptions& options) {
  const std::string id = in.ReadString();
  if (id != task->spec().id) {
    throw std::runtime_error(in.context() + " is for task '" + id + "', not '" + task->spec().id + "'");
  }
  SacSettings settings = ReadSacSettings(in);
  CheckCheckpointSizes(in, settings, task->spec().obs_dim, task->spec().act_dim);
  settings.threads = options.threads;
  settings.buffer_size = std::max(settings.buffer_size, options.buffer_size);
  settings.Validate();
  auto trainer = std::make_unique<SacTrainer>(std::move(task), settings);
  trainer->sac_.Deserialize(in);
  trainer->episode_rng_ = LoadRng(in.ReadString(), in.context());
  const long env_steps = static_cast<long>(in.ReadU64()), episodes = static_cast<long>(in.ReadU64());
  const bool needs_reset = in.ReadU32() != 0;
  const double episode_return = in.ReadF64();
  const long episode_length = static_cast<long>(in.ReadU64());
  auto check = [&in](bool ok, const char* field, const std::string& bound, const std::string& value) {
    if (!ok) throw std::runtime_error(in.context() + ": " + field + " should be " + bound + ", got " + value);
  };
  check(env_steps >= 0, "env_steps", ">= 0", std::to_string(env_steps));
  check(episodes >= 0 && episodes <= env_steps, "episodes", "in [0, env_steps]", std::to_string(episodes));
  check(std::isfinite(episode_return), "episode_return", "finite", std::to_string(episode_return));
  check(episode_length >= 0 && episode_length <= env_steps, "episode_length", "in [0, env_steps]",
        std::to_string(episode_length));
  trainer->env_steps_ = env_steps;
  trainer->episodes_ = episodes;
  trainer->needs_reset_ = needs_reset;
  trainer->episode_return_ = episode_return;
  trainer->episode_length_ = episode_length;
  in.ReadDoubles(trainer->obs_.data(), trainer->obs_.size());
  for (size_t i = 0; i < trainer->obs_.size(); ++i) {
    check(std::isfinite(trainer->obs_[i]), "the current observation", "finite",
          "entry " + std::to_string(i) + " = " + std::to_string(trainer->obs_[i]));
  }
  trainer->task_->LoadState(in);
  in.ExpectEnd();
  return trainer;
}

}  // namespace copac::rl
