// MyoSuite 2.1 myoElbowPose1D6MRandom-v0 (the paper's "MyoSim Arm Reach"): one elbow hinge
// driven by 6 muscles towards a random target angle.
#pragma once

#include "sim/tasks/myo_task.h"

namespace copac::sim {

class MyoElbowPose : public MyoTask {
 public:
  // myosuite_dir holds envs/myo/assets/elbow/myoelbow_1dof6muscles.xml and simhive/myo_sim.
  explicit MyoElbowPose(const std::string& myosuite_dir);
  std::vector<double> target() const override { return {target_}; }

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void Observe(double* obs) const override;
  void StoreTarget(const double* target) override { target_ = target[0]; }
  int target_size() const override { return 1; }

  double target_ = 0.0;
};

}  // namespace copac::sim
