#include "sim/tasks/myo_elbow_pose.h"

#include <cmath>

namespace copac::sim {
namespace {

// MyoSuite's registration: target range (0, 2.27), pose_thd 0.175, reward weights
// pose 1, bonus 4, act_reg 1, penalty 50, far_th = 2 pi.
constexpr double kTargetHigh = 2.27;
constexpr double kPoseThreshold = 0.175;
constexpr double kFarThreshold = 2.0 * M_PI;

}  // namespace

MyoElbowPose::MyoElbowPose(const std::string& myosuite_dir)
    : MyoTask(SymmetricBoxSpec("myoElbowPose1D6MRandom-v0", 9, 10.0, 6, 1.0, 100, /*obs_float32=*/true),
              myosuite_dir + "/envs/myo/assets/elbow/myoelbow_1dof6muscles.xml") {
  // MyoSuite's rwd_dict of the pose task (unweighted terms; dense is the reward), then its sim time
  DeclareInfo({"pose", "bonus", "penalty", "act_reg", "sparse", "solved", "done", "dense", "time"});
}

// [qpos, qvel * dt, target - qpos, act(6)]
void MyoElbowPose::Observe(double* obs) const {
  const int i = ObserveJoints(obs);
  obs[i] = target_ - d()->qpos[0];
  ObserveActivation(obs);
}

void MyoElbowPose::DoReset(std::mt19937_64& rng, double* obs) {
  // MyoSuite draws the target first, then the start angle uniformly in the joint range
  target_ = std::uniform_real_distribution<double>(0.0, kTargetHigh)(rng);
  const double* range = m()->jnt_range;
  const double qpos = std::uniform_real_distribution<double>(range[0], range[1])(rng);
  ResetTo(&qpos);
  Observe(obs);
}

StepResult MyoElbowPose::DoStep(const double* action, double* obs) {
  const bool unstable = !Actuate(action);
  Observe(obs);
  const double dist = std::abs(target_ - d()->qpos[0]);
  double act_norm = 0.0;
  for (int i = 0; i < na(); ++i) act_norm += d()->act[i] * d()->act[i];
  act_norm = std::sqrt(act_norm) / na();
  const double bonus = (dist < kPoseThreshold ? 1.0 : 0.0) + (dist < 1.5 * kPoseThreshold ? 1.0 : 0.0);
  StepResult result = ScoreDistance(dist, bonus, dist<kPoseThreshold, dist> kFarThreshold, act_norm);
  result.unstable = unstable;
  return result;
}

}  // namespace copac::sim
