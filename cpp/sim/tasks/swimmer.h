// Gymnasium 0.29.1 Swimmer-v4 on MuJoCo 2.2 (default weights, x and y excluded from obs).
#pragma once

#include "sim/mujoco_task.h"

namespace copac::sim {

class Swimmer : public MujocoTask {
 public:
  // model_dir holds Gymnasium's MJCF (swimmer.xml).
  explicit Swimmer(const std::string& model_dir);

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void Observe(double* obs) const override;
};

}  // namespace copac::sim
