// The task interface: one episodic world MDP (Gymnasium semantics) behind Reset and Step.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nn/binary_io.h"

namespace copac::sim {

using Vec = Eigen::VectorXd;

// What a task is: dimensions, bounds and episode length, fixed at construction.
struct TaskSpec {
  std::string id;               // registry id, e.g. "Swimmer-v4"
  int obs_dim = 0;              // observation length
  int act_dim = 0;              // action length
  std::vector<double> act_low;  // action box, act_dim entries
  std::vector<double> act_high;
  std::vector<double> obs_low;  // observation box, obs_dim entries (may be +-inf)
  std::vector<double> obs_high;
  int max_episode_steps = 0;  // time limit; the step that reaches it is truncated
  double dt = 0.0;            // seconds of simulated time per step
  bool obs_float32 = false;   // Gymnasium's observation space is float32 (else float64)
};

// A spec whose boxes have one bound in every coordinate: actions in [-act_bound, act_bound]^act_dim,
// observations in [-obs_bound, obs_bound]^obs_dim (infinity for unbounded ones). dt stays 0 for
// the task to set (MujocoTask sets it from the model).
TaskSpec SymmetricBoxSpec(std::string id, int obs_dim, double obs_bound, int act_dim, double act_bound,
                          int max_episode_steps, bool obs_float32 = false);

struct StepResult {
  double reward = 0.0;
  bool terminated = false;  // a true end of the MDP (the task's own rule)
  bool truncated = false;   // the time limit, or the simulation became unstable
  bool unstable = false;    // MuJoCo hit a bad qpos/qvel/qacc and reset itself: the step is void
};

// A sim-to-real perturbation of the world: the online phase runs on a perturbed world while the
// world critic and M-hat keep the nominal one.
struct Perturbation {
  double gravity_scale = 1.0;  // gravity multiplied by this (Pendulum and the MuJoCo tasks)
  double obs_scale = 1.0;      // every observation the task reports multiplied by this
  // Throws std::invalid_argument naming the field unless both are finite and positive.
  void Validate() const;
};

// Lifecycle: construct, Reset(seed), Step until terminated or truncated, Reset again.
// Reset and Step validate their arguments and throw std::invalid_argument or
// std::logic_error naming the problem; the subclasses implement DoReset and DoStep.
class Task {
 public:
  explicit Task(TaskSpec spec) : spec_(std::move(spec)) {}
  virtual ~Task() = default;
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  const TaskSpec& spec() const { return spec_; }

  // Starts an episode; all randomness of the episode's start comes from `seed`.
  // Writes the first observation into obs (obs_dim entries).
  void Reset(uint64_t seed, Eigen::Ref<Vec> obs);

  // Applies `action` (act_dim entries, finite; values outside the box are passed to the task
  // as Gymnasium would, where the task or MuJoCo clamps them) and writes the next observation.
  StepResult Step(const Eigen::Ref<const Vec>& action, Eigen::Ref<Vec> obs);

  // Physical state as Gymnasium's MuJoCo envs see it (Pendulum: qpos = [theta], qvel = [thetadot]).
  virtual int nq() const = 0;
  virtual int nv() const = 0;
  virtual void GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec> qvel) const = 0;
  // Puts the task into a state (Gymnasium's set_state), re-opens the episode and writes the
  // observation of that state. The step counter is kept.
  void SetState(const Eigen::Ref<const Vec>& qpos, const Eigen::Ref<const Vec>& qvel, Eigen::Ref<Vec> obs);

  // Everything needed to continue the current episode bit for bit (the episode clock, the
  // reset RNG and the simulator's whole state), for checkpoints of a run in progress. Only
  // valid for a task of the same id built against the same MuJoCo.
  void SaveState(nn::BinaryWriter& out) const;
  void LoadState(nn::BinaryReader& in);

  // Applies a perturbation from the next step on (SetPerturbation({}) restores the nominal
  // world). Throws std::invalid_argument if it is invalid or the task has no gravity to scale.
  void SetPerturbation(const Perturbation& perturbation);
  const Perturbation& perturbation() const { return perturbation_; }

  int elapsed_steps() const { return elapsed_steps_; }
  bool episode_active() const { return active_; }

  // Changes the time limit from the next step on (spec().max_episode_steps follows); kNoTimeLimit
  // leaves the truncation to the caller (Gymnasium's TimeLimit wrapper). Throws
  // std::invalid_argument unless max_episode_steps >= 1. Not part of SaveState.
  static constexpr int kNoTimeLimit = 2147483647;
  void SetTimeLimit(int max_episode_steps);

  // Re-opens an episode that ended (terminated or truncated) so that Step continues from its last
  // state, as a Gymnasium env steps on when asked to; the step counter keeps counting. Throws
  // std::logic_error before the first Reset.
  void ContinueEpisode();

  // The named terms of the last Step (the peer's info keys: Gymnasium's reward_dist, reward_ctrl,
  // ...; MyoSuite's rwd_dict keys and its sim time), fixed per task and written by Step without
  // allocating. Empty for a task whose peer reports no terms (Pendulum, InvertedDoublePendulum).
  const std::vector<std::string>& info_names() const { return info_names_; }
  const Vec& info_values() const { return info_values_; }

 protected:
  virtual void DoReset(std::mt19937_64& rng, double* obs) = 0;
  // Fills reward, terminated and unstable; the base class adds the time limit.
  virtual StepResult DoStep(const double* action, double* obs) = 0;
  virtual void DoSetState(const double* qpos, const double* qvel, double* obs) = 0;
  virtual void SerializeState(nn::BinaryWriter& out) const = 0;
  virtual void DeserializeState(nn::BinaryReader& in) = 0;
  // Gravity = nominal gravity x scale; the default is a task without gravity (throws unless 1).
  virtual void ScaleGravity(double scale);

  // Called once by a subclass constructor: the names of the terms its DoStep writes to info().
  void DeclareInfo(std::vector<std::string> names);
  double* info() { return info_values_.data(); }

  // Throws std::invalid_argument unless `v` has `size` finite entries.
  static void CheckVector(const Eigen::Ref<const Vec>& v, int size, const char* what);

 private:
  TaskSpec spec_;
  std::mt19937_64 rng_;
  int elapsed_steps_ = 0;
  bool active_ = false;
  bool started_ = false;  // Reset (or LoadState of a started episode) happened
  Perturbation perturbation_;
  std::vector<std::string> info_names_;
  Vec info_values_;
};

}  // namespace copac::sim
