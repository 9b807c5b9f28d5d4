// Gymnasium 0.29.1 Reacher-v4 on MuJoCo 2.2.
#include "sim/tasks/gymnasium_mujoco.h"

#include <cmath>
#include <limits>
#include <vector>

#include "sim/mujoco_task.h"

namespace copac::sim {
namespace {

class Reacher final : public MujocoTask {
 public:
  explicit Reacher(const std::string& model_dir)
      : MujocoTask(SymmetricBoxSpec("Reacher-v4", 11, std::numeric_limits<double>::infinity(), 2, 1.0, 50),
                   model_dir + "/reacher.xml", 2),
        fingertip_(BodyId("fingertip")),
        target_(BodyId("target")) {
    DeclareInfo({"reward_dist", "reward_ctrl"});  // Gymnasium's info keys
  }

 private:
  // [cos(arm angles), sin(arm angles), target xy, arm velocities, fingertip - target (xyz)]
  void Observe(double* obs) const override {
    const mjData* data = d();
    obs[0] = std::cos(data->qpos[0]);
    obs[1] = std::cos(data->qpos[1]);
    obs[2] = std::sin(data->qpos[0]);
    obs[3] = std::sin(data->qpos[1]);
    obs[4] = data->qpos[2];
    obs[5] = data->qpos[3];
    obs[6] = data->qvel[0];
    obs[7] = data->qvel[1];
    for (int k = 0; k < 3; ++k) obs[8 + k] = data->xpos[3 * fingertip_ + k] - data->xpos[3 * target_ + k];
  }

  void DoReset(std::mt19937_64& rng, double* obs) override {
    mj_resetData(m(), d());
    std::vector<double> qpos(nq()), qvel(nv());
    std::uniform_real_distribution<double> pos_noise(-0.1, 0.1);
    for (int i = 0; i < nq(); ++i) qpos[i] = m()->qpos0[i] + pos_noise(rng);
    // the goal: uniform in the disc of radius 0.2, by rejection from the square
    std::uniform_real_distribution<double> goal(-0.2, 0.2);
    double gx, gy;
    do {
      gx = goal(rng);
      gy = goal(rng);
    } while (std::hypot(gx, gy) >= 0.2);
    qpos[nq() - 2] = gx;
    qpos[nq() - 1] = gy;
    std::uniform_real_distribution<double> vel_noise(-0.005, 0.005);
    for (int i = 0; i < nv(); ++i) qvel[i] = vel_noise(rng);
    qvel[nv() - 2] = qvel[nv() - 1] = 0.0;
    SetQposQvel(qpos.data(), qvel.data());
    Observe(obs);
  }

  StepResult DoStep(const double* action, double* obs) override {
    // Gymnasium scores the distance of the state before the step and the raw action
    double dist2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double diff = d()->xpos[3 * fingertip_ + k] - d()->xpos[3 * target_ + k];
      dist2 += diff * diff;
    }
    const double ctrl_cost = action[0] * action[0] + action[1] * action[1];
    StepResult result;
    result.reward = -std::sqrt(dist2) - ctrl_cost;
    info()[0] = -std::sqrt(dist2);
    info()[1] = -ctrl_cost;
    result.unstable = !Simulate(action);
    Observe(obs);
    return result;
  }

  int fingertip_;
  int target_;
};

}  // namespace

std::unique_ptr<Task> MakeReacher(const std::string& model_dir) { return std::make_unique<Reacher>(model_dir); }

}  // namespace copac::sim
