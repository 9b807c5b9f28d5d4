// SAC over a C++ task: collect, store, update, in resumable chunks that Python drives.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rl/sac.h"
#include "sim/task.h"

namespace copac::rl {

// What one Run(steps) call did.
struct TrainerChunk {
  long env_steps = 0;                   // total env steps after the chunk
  long updates = 0;                     // gradient steps in the chunk
  std::vector<double> episode_returns;  // episodes that ended in the chunk
  std::vector<long> episode_lengths;
  std::vector<long> episode_end_steps;                             // total env steps when each ended
  double critic_loss = 0, actor_loss = 0, alpha = 0, entropy = 0;  // means over the chunk's updates
};

// What a resumed run may change; neither alters what was learned.
struct ResumeOptions {
  int threads = 1;       // SacSettings::threads (checkpoints do not store it)
  long buffer_size = 0;  // grows the replay buffer to this capacity if larger; it never shrinks
};

class SacTrainer {
 public:
  // Takes ownership of the task; the learner's dimensions follow the task's.
  SacTrainer(std::unique_ptr<sim::Task> task, SacSettings settings);

  // Runs `steps` environment steps (each followed by settings.gradient_steps updates once
  // more than learning_starts steps were collected). Exploration draws from the learner's RNG,
  // episode seeds from the trainer's, so a run is a function of settings.seed alone. Throws
  // std::runtime_error, leaving the networks untouched by the bad data, if the task returns
  // a non-finite observation or reward.
  TrainerChunk Run(long steps);

  // Returns of `episodes` deterministic (tanh(mean)) episodes on `task`, seeded from `seed`.
  // `task` must have this trainer's task id dimensions; it is usually a second instance.
  std::vector<double> Evaluate(sim::Task& task, int episodes, uint64_t seed);

  // The whole run: settings, learner, trainer counters and RNG, the current observation and
  // the task's state mid-episode; the replay buffer if with_buffer (without it a resumed run
  // restarts from an empty buffer). Versioned, checksummed, written atomically.
  void Save(const std::string& path, bool with_buffer) const;
  // Restores a run saved by Save; `task` must be a fresh task of the same id.
  static std::unique_ptr<SacTrainer> Load(const std::string& path, std::unique_ptr<sim::Task> task,
                                          const ResumeOptions& options = {});
  // Load on a checkpoint's payload already in memory (what follows the file header; the
  // fuzz target drives this). Every size read is bounded and checked against the bytes left
  // before the trainer is built; errors are std::runtime_error naming in.context().
  static std::unique_ptr<SacTrainer> Restore(nn::BinaryReader& in, std::unique_ptr<sim::Task> task,
                                             const ResumeOptions& options = {});

  Sac& sac() { return sac_; }
  const sim::Task& task() const { return *task_; }
  long env_steps() const { return env_steps_; }
  long episodes() const { return episodes_; }

  // [-1, 1] -> the task's action box.
  void ToTaskAction(const double* unit, double* task_action) const;

 private:
  std::unique_ptr<sim::Task> task_;
  Sac sac_;
  Rng episode_rng_;
  sim::Vec obs_, next_obs_, action_, task_action_;
  bool needs_reset_ = true;
  double episode_return_ = 0.0;
  long episode_length_ = 0;
  long env_steps_ = 0;
  long episodes_ = 0;
};

}  // namespace copac::rl
