// Gymnasium 0.29.1 InvertedDoublePendulum-v4 on MuJoCo 2.2.
#pragma once

#include "sim/mujoco_task.h"

namespace copac::sim {

class InvertedDoublePendulum : public MujocoTask {
 public:
  // model_dir holds Gymnasium's MJCF (inverted_double_pendulum.xml).
  explicit InvertedDoublePendulum(const std::string& model_dir);

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void Observe(double* obs) const override;
};

}  // namespace copac::sim
