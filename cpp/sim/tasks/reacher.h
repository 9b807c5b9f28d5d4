// Gymnasium 0.29.1 Reacher-v4 on MuJoCo 2.2.
#pragma once

#include "sim/mujoco_task.h"

namespace copac::sim {

class Reacher : public MujocoTask {
 public:
  // model_dir holds Gymnasium's MJCF (reacher.xml).
  explicit Reacher(const std::string& model_dir);

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void Observe(double* obs) const override;

  int fingertip_;
  int target_;
};

}  // namespace copac::sim
