// MyoSuite 2.1 myoHandReachFixed-v0 (the paper's "MyoSim Hand Pose"): 39 muscles move five
// fingertips to fixed targets.
#pragma once

#include <array>

#include "sim/tasks/myo_task.h"

namespace copac::sim {

class MyoHandReach : public MyoTask {
 public:
  // myosuite_dir holds envs/myo/assets/hand/myohand_pose.xml and simhive/myo_sim.
  explicit MyoHandReach(const std::string& myosuite_dir);
  std::vector<double> target() const override { return {target_.begin(), target_.end()}; }

  // MyoSuite's fixed targets, thumb, index, middle, ring, little (x, y, z each).
  static const std::array<double, 15> kFixedTargets;

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void Observe(double* obs) const override;
  void StoreTarget(const double* target) override;
  int target_size() const override { return 15; }
  double ReachDistance() const;

  std::array<int, 5> tip_sites_;
  std::array<int, 5> target_sites_;
  std::array<double, 15> target_;
};

}  // namespace copac::sim
