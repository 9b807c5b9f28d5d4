// A sim::Task whose Reset and Step call a task object that lives in Python (LunarLander: the
// GymnasiumTask over Gymnasium's Box2D env), so that M-hat and Q calibration, which step a
// sim::Task, run on it unchanged. It lives in bindings/ because the core does not know Python.
#pragma once

#include <pybind11/pybind11.h>

#include "sim/task.h"

namespace copac::bindings {

// The Python object needs what tasks.GymnasiumTask has: id, obs_dim, act_low, act_high,
// max_episode_steps (obs_low, obs_high, dt and obs_float32 are read when present), reset(seed)
// -> obs, and step(action) -> (obs, reward, terminated, truncated, info).
//
// Every call into Python takes the GIL itself, so the task may be stepped from C++ that released
// it (the agent's end_episode). A Python exception in reset or step propagates unchanged (its
// type and message) with a note naming the call; a result of the wrong shape, a non-finite
// observation or reward, or a missing attribute is a ValueError / TypeError naming it. Each
// step allocates (Python objects): this task is exempt from the per-step no-allocation rule.
// M-hat episodes start from resets, so there is no physical state to get, set or save.
class PythonTask final : public sim::Task {
 public:
  // Reads the spec from `task`'s attributes; throws TypeError / ValueError naming a missing or
  // bad one. Call with the GIL held.
  explicit PythonTask(pybind11::object task);
  ~PythonTask() override;

  int nq() const override { return 0; }
  int nv() const override { return 0; }
  void GetState(Eigen::Ref<sim::Vec> qpos, Eigen::Ref<sim::Vec> qvel) const override;

  const pybind11::object& object() const { return task_; }

 protected:
  // Draws the Python seed from `rng`, so a reset seed gives the same episode start every time.
  void DoReset(std::mt19937_64& rng, double* obs) override;
  sim::StepResult DoStep(const double* action, double* obs) override;
  void DoSetState(const double* qpos, const double* qvel, double* obs) override;
  void SerializeState(nn::BinaryWriter& out) const override;
  void DeserializeState(nn::BinaryReader& in) override;

 private:
  // Copies a returned observation into obs after checking its shape and finiteness.
  void ReadObservation(const pybind11::handle& value, const char* call, double* obs) const;

  pybind11::object task_;
};

}  // namespace copac::bindings
