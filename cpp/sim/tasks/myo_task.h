// What MyoSuite 2.1's muscle tasks share: 10 x 2 ms physics steps per control step (50 Hz),
// muscle commands through MyoSuite's sigmoid, qvel observed as qvel * dt, the muscle
// activation state appended to the observation, and reset to zero time, velocity and
// activation. The MuJoCo 2.2 model files come from the pinned myosuite wheel.
#pragma once

#include <optional>
#include <vector>

#include "sim/mujoco_task.h"

namespace copac::sim {

class MyoTask : public MujocoTask {
 public:
  // MyoSuite's normalisation of an action a in [-1, 1] for a muscle: 1 / (1 + exp(-5 (a - 0.5))).
  // Not clipped first; MuJoCo clamps the result to the actuator's ctrlrange.
  static double MuscleCommand(double action);

  // Muscle activation state (mjData.act), na entries.
  int na() const { return m()->na; }
  std::vector<double> activation() const;
  // Sets the activation state and returns the observation of the resulting state.
  void SetActivation(const Eigen::Ref<const Vec>& act, Eigen::Ref<Vec> obs);

  // The task's target (elbow: the joint angle; hand: five fingertip positions, 15 values).
  virtual std::vector<double> target() const = 0;
  void SetTarget(const Eigen::Ref<const Vec>& target, Eigen::Ref<Vec> obs);

 protected:
  MyoTask(TaskSpec spec, const std::string& model_path);

  // MyoSuite's step: muscle commands -> ctrl, 10 x mj_step, then mj_forward. False if unstable.
  bool Actuate(const double* action);
  // MyoSuite's robot reset: mj_resetData, then qpos, zero qvel, mj_forward.
  void ResetTo(const double* qpos);
  // The observation tail [qpos, qvel * dt, ..., act]: writes qpos and qvel * dt at obs[0..],
  // returns the index after them.
  int ObserveJoints(double* obs) const;
  void ObserveActivation(double* obs) const;

  // MyoSuite's reward of its pose and reach tasks at the step's distance to the target: dense =
  // -dist + 4 bonus - act_reg - 50 far (act_reg: the activation cost, for a task that weighs one),
  // terminated when far, and the rwd_dict in info() in MyoSuite's order: the distance term
  // (-dist), bonus, penalty, [-act_reg,] sparse (-dist), solved, done, dense, then the sim time.
  StepResult ScoreDistance(double dist, double bonus, bool solved, bool far, std::optional<double> act_reg);

  virtual void StoreTarget(const double* target) = 0;
  virtual int target_size() const = 0;
  // the physics plus the target
  void SerializeState(nn::BinaryWriter& out) const override;
  void DeserializeState(nn::BinaryReader& in) override;

 private:
  void CheckObsSize(const Eigen::Ref<Vec>& obs) const;

  std::vector<bool> is_muscle_;
  std::vector<double> ctrl_;
};

}  // namespace copac::sim
