// Shared machinery of the MuJoCo tasks: model loading, state access, frame-skipped stepping
// and detection of MuJoCo 2.2's silent reset on a bad state.
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "sim/task.h"

namespace copac::sim {

class MujocoTask : public Task {
 public:
  int nq() const override { return model_->nq; }
  int nv() const override { return model_->nv; }
  void GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec> qvel) const override;

  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  int frame_skip() const { return frame_skip_; }

 protected:
  // Loads `model_path` (std::runtime_error if missing, MujocoError if MuJoCo rejects it).
  // spec.dt is set to timestep * frame_skip.
  MujocoTask(TaskSpec spec, const std::string& model_path, int frame_skip);

  // ctrl <- ctrl, then frame_skip x mj_step. Returns false if MuJoCo found a bad qpos, qvel
  // or qacc during the steps (2.2 then silently resets the state, so the step is void).
  bool StepPhysics(const double* ctrl);
  // Gymnasium's do_simulation: StepPhysics, then mj_rnePostConstraint.
  bool Simulate(const double* ctrl);
  // The whole mjData (info header and main buffer), so that a restored task continues exactly,
  // stale-by-one-substep quantities included.
  void SerializeState(nn::BinaryWriter& out) const override;
  void DeserializeState(nn::BinaryReader& in) override;
  // opt.gravity = the model file's gravity x scale
  void ScaleGravity(double scale) override;

  // Gymnasium's set_state: copy qpos and qvel, then mj_forward.
  void SetQposQvel(const double* qpos, const double* qvel);
  // The task's observation of the current state (obs_dim entries).
  virtual void Observe(double* obs) const = 0;
  // SetQposQvel, then Observe: a MuJoCo task's state is its qpos and qvel.
  void DoSetState(const double* qpos, const double* qvel, double* obs) override;

  // Id lookups that throw MujocoError naming the missing element.
  int BodyId(const char* name) const;
  int SiteId(const char* name) const;
  int JointId(const char* name) const;

  mjModel* m() { return model_.get(); }
  mjData* d() { return data_.get(); }
  const mjModel* m() const { return model_.get(); }
  const mjData* d() const { return data_.get(); }

 private:
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  static TaskSpec WithDt(TaskSpec spec, const mjModel* model, int frame_skip);
  static mjModel* LoadModel(const std::string& path);
  MujocoTask(TaskSpec spec, mjModel* model, int frame_skip);

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  int frame_skip_;
  mjtNum nominal_gravity_[3];
};

}  // namespace copac::sim
