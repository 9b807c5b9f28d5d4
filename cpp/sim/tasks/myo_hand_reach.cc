#include "sim/tasks/myo_hand_reach.h"

#include <cmath>
#include <cstring>

namespace copac::sim {
namespace {

// MyoSuite's registration: far_th 0.044 (x 5 tips), near threshold 5 x 0.0125, weights
// reach 1, bonus 4, penalty 50 (act_reg 0).
constexpr double kFarThreshold = 0.044 * 5;
constexpr double kNearThreshold = 0.0125 * 5;
constexpr const char* kTips[5] = {"THtip", "IFtip", "MFtip", "RFtip", "LFtip"};

}  // namespace

const std::array<double, 15> MyoHandReach::kFixedTargets = {
    -0.165, -0.537, 1.495, -0.151, -0.547, 1.455, -0.146, -0.547, 1.447, -0.148, -0.543, 1.445, -0.148, -0.528, 1.434};

MyoHandReach::MyoHandReach(const std::string& myosuite_dir)
    : MyoTask(SymmetricBoxSpec("myoHandReachFixed-v0", 115, 10.0, 39, 1.0, 100, /*obs_float32=*/true),
              myosuite_dir + "/envs/myo/assets/hand/myohand_pose.xml"),
      target_(kFixedTargets) {
  // MyoSuite's rwd_dict of the reach task (unweighted terms; dense is the reward), then its sim time
  DeclareInfo({"reach", "bonus", "penalty", "sparse", "solved", "done", "dense", "time"});
  for (int k = 0; k < 5; ++k) {
    tip_sites_[k] = SiteId(kTips[k]);
    target_sites_[k] = SiteId((std::string(kTips[k]) + "_target").c_str());
  }
  StoreTarget(target_.data());
}

// the target sites sit on the world body, so their site_pos is their world position
void MyoHandReach::StoreTarget(const double* target) {
  std::memcpy(target_.data(), target, sizeof(double) * 15);
  for (int k = 0; k < 5; ++k) std::memcpy(m()->site_pos + 3 * target_sites_[k], target + 3 * k, sizeof(double) * 3);
}

// [qpos(23), qvel * dt(23), tip_pos(15), reach_err = target - tip (15), act(39)]
void MyoHandReach::Observe(double* obs) const {
  int i = ObserveJoints(obs);
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < 3; ++j) obs[i + 3 * k + j] = d()->site_xpos[3 * tip_sites_[k] + j];
  }
  i += 15;
  for (int k = 0; k < 15; ++k) obs[i + k] = target_[k] - obs[i - 15 + k];
  ObserveActivation(obs);
}

double MyoHandReach::ReachDistance() const {
  double sum = 0.0;
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < 3; ++j) {
      const double err = target_[3 * k + j] - d()->site_xpos[3 * tip_sites_[k] + j];
      sum += err * err;
    }
  }
  return std::sqrt(sum);
}

void MyoHandReach::DoReset(std::mt19937_64&, double* obs) {
  // fixed targets and a start at qpos0 (all zeros): nothing random
  StoreTarget(kFixedTargets.data());
  std::vector<double> qpos0(m()->qpos0, m()->qpos0 + nq());
  ResetTo(qpos0.data());
  Observe(obs);
}

StepResult MyoHandReach::DoStep(const double* action, double* obs) {
  const bool unstable = !Actuate(action);
  Observe(obs);
  const double dist = ReachDistance();
  // MyoSuite does not apply the far penalty while sim time <= 2 dt (only the first step)
  const bool far = d()->time > 2.0 * spec().dt && dist > kFarThreshold;
  const double bonus = (dist < 2.0 * kNearThreshold ? 1.0 : 0.0) + (dist < kNearThreshold ? 1.0 : 0.0);
  StepResult result = ScoreDistance(dist, bonus, dist < kNearThreshold, far, std::nullopt);  // no act_reg weight
  result.unstable = unstable;
  return result;
}

}  // namespace copac::sim
