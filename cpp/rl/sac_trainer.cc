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
  nn::BinaryReader in(nn::ReadChecksummedFile(path, kMagic, kVersion, &version),
                      "SAC checkpoint '" + path + "'");
  const std::string id = in.ReadString();
  if (id != task->spec().id) {
    throw std::runtime_error(in.context() + " is for task '" + id + "', not '" + task->spec().id + "'");
  }
  SacSettings settings = ReadSacSettings(in);
  settings.threads = options.threads;
  settings.buffer_size = std::max(settings.buffer_size, options.buffer_size);
  settings.Validate();
  auto trainer = std::make_unique<SacTrainer>(std::move(task), settings);
  trainer->sac_.Deserialize(in);
  trainer->episode_rng_ = LoadRng(in.ReadString(), in.context());
  trainer->env_steps_ = static_cast<long>(in.ReadU64());
  trainer->episodes_ = static_cast<long>(in.ReadU64());
  trainer->needs_reset_ = in.ReadU32() != 0;
  trainer->episode_return_ = in.ReadF64();
  trainer->episode_length_ = static_cast<long>(in.ReadU64());
  in.ReadDoubles(trainer->obs_.data(), trainer->obs_.size());
  trainer->task_->LoadState(in);
  in.ExpectEnd();
  return trainer;
}

}  // namespace copac::rl
