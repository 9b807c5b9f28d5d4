#include "sim/task.h"
#include "base/field_check.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace copac::sim {

TaskSpec SymmetricBoxSpec(std::string id, int obs_dim, double obs_bound, int act_dim, double act_bound,
                          int max_episode_steps, bool obs_float32) {
  TaskSpec spec;
  spec.id = std::move(id);
  spec.obs_dim = obs_dim;
  spec.act_dim = act_dim;
  spec.act_low.assign(act_dim, -act_bound);
  spec.act_high.assign(act_dim, act_bound);
  spec.obs_low.assign(obs_dim, -obs_bound);
  spec.obs_high.assign(obs_dim, obs_bound);
  spec.max_episode_steps = max_episode_steps;
  spec.obs_float32 = obs_float32;
  return spec;
}

void Task::CheckVector(const Eigen::Ref<const Vec>& v, int size, const char* what) {
  if (v.size() != size) {
    throw std::invalid_argument(std::string(what) + ".size should be " + std::to_string(size) + ", got " +
                                std::to_string(v.size()));
  }
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(std::string(what) + "[" + std::to_string(i) + "] is not finite (" +
                                  std::to_string(v[i]) + ")");
    }
  }
}

void Perturbation::Validate() const {
  const FieldCheck check("Perturbation");
  check.Require(std::isfinite(gravity_scale) && gravity_scale > 0, "gravity_scale", "finite and > 0", gravity_scale);
  check.Require(std::isfinite(obs_scale) && obs_scale > 0, "obs_scale", "finite and > 0", obs_scale);
}

void Task::SetPerturbation(const Perturbation& perturbation) {
  perturbation.Validate();
  ScaleGravity(perturbation.gravity_scale);
  perturbation_ = perturbation;
}

void Task::ScaleGravity(double scale) {
  if (scale != 1.0) {
    throw std::invalid_argument("task " + spec_.id + " has no gravity to scale (gravity_scale " +
                                std::to_string(scale) + ")");
  }
}

void Task::Reset(uint64_t seed, Eigen::Ref<Vec> obs) {
  if (obs.size() != spec_.obs_dim) {
    throw std::invalid_argument("obs.size should be " + std::to_string(spec_.obs_dim) + ", got " +
                                std::to_string(obs.size()));
  }
  rng_.seed(seed);
  DoReset(rng_, obs.data());
  if (perturbation_.obs_scale != 1.0) obs *= perturbation_.obs_scale;
  elapsed_steps_ = 0;
  active_ = true;
  started_ = true;
}

void Task::SetTimeLimit(int max_episode_steps) {
  if (max_episode_steps < 1) {
    throw std::invalid_argument("max_episode_steps should be >= 1, got " + std::to_string(max_episode_steps));
  }
  spec_.max_episode_steps = max_episode_steps;
}

void Task::ContinueEpisode() {
  if (!started_) {
    throw std::logic_error(spec_.id + ": no episode to continue; call Reset first");
  }
  active_ = true;
}

void Task::DeclareInfo(std::vector<std::string> names) {
  info_names_ = std::move(names);
  info_values_ = Vec::Zero(static_cast<Eigen::Index>(info_names_.size()));
}

StepResult Task::Step(const Eigen::Ref<const Vec>& action, Eigen::Ref<Vec> obs) {
  if (!active_) {
    throw std::logic_error(spec_.id + ": Step called without an active episode; call Reset first");
  }
  CheckVector(action, spec_.act_dim, "action");
  if (obs.size() != spec_.obs_dim) {
    throw std::invalid_argument("obs.size should be " + std::to_string(spec_.obs_dim) + ", got " +
                                std::to_string(obs.size()));
  }
  StepResult result = DoStep(action.data(), obs.data());
  if (perturbation_.obs_scale != 1.0) obs *= perturbation_.obs_scale;
  ++elapsed_steps_;
  if (elapsed_steps_ >= spec_.max_episode_steps || result.unstable) result.truncated = true;
  if (result.terminated || result.truncated) active_ = false;
  return result;
}

void Task::SetState(const Eigen::Ref<const Vec>& qpos, const Eigen::Ref<const Vec>& qvel, Eigen::Ref<Vec> obs) {
  CheckVector(qpos, nq(), "qpos");
  CheckVector(qvel, nv(), "qvel");
  if (obs.size() != spec_.obs_dim) {
    throw std::invalid_argument("obs.size should be " + std::to_string(spec_.obs_dim) + ", got " +
                                std::to_string(obs.size()));
  }
  DoSetState(qpos.data(), qvel.data(), obs.data());
  if (perturbation_.obs_scale != 1.0) obs *= perturbation_.obs_scale;
  active_ = true;
  started_ = true;
}

void Task::SaveState(nn::BinaryWriter& out) const {
  out.WriteString(spec_.id);
  out.WriteI32(elapsed_steps_);
  out.WriteU32(active_ ? 1 : 0);
  std::ostringstream rng;
  rng << rng_;
  out.WriteString(rng.str());
  SerializeState(out);
}

void Task::LoadState(nn::BinaryReader& in) {
  const std::string id = in.ReadString();
  if (id != spec_.id) {
    throw std::runtime_error(in.context() + ": holds the state of task '" + id + "', not '" + spec_.id + "'");
  }
  const int elapsed = in.ReadI32();
  if (elapsed < 0 || elapsed > spec_.max_episode_steps) {
    throw std::runtime_error(in.context() + ": elapsed steps should be in [0, " +
                             std::to_string(spec_.max_episode_steps) + "] for task '" + spec_.id + "', got " +
                             std::to_string(elapsed));
  }
  const bool active = in.ReadU32() != 0;
  std::istringstream rng(in.ReadString());
  std::mt19937_64 engine;
  rng >> engine;
  if (!rng) throw std::runtime_error(in.context() + ": unreadable task RNG state");
  DeserializeState(in);
  elapsed_steps_ = elapsed;
  active_ = active;
  started_ = active || elapsed > 0;
  rng_ = engine;
}

}  // namespace copac::sim
