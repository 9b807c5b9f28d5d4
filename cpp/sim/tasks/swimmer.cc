// Gymnasium 0.29.1 Swimmer-v4 on MuJoCo 2.2 (default weights, x and y excluded from obs).
#include "sim/tasks/gymnasium_mujoco.h"

#include <cmath>
#include <limits>
#include <vector>

#include "sim/mujoco_task.h"

namespace copac::sim {
namespace {

constexpr double kForwardRewardWeight = 1.0;
constexpr double kCtrlCostWeight = 1e-4;
constexpr double kResetNoise = 0.1;

class Swimmer final : public MujocoTask {
 public:
  explicit Swimmer(const std::string& model_dir)
      : MujocoTask(SymmetricBoxSpec("Swimmer-v4", 8, std::numeric_limits<double>::infinity(), 2, 1.0, 1000),
                   model_dir + "/swimmer.xml", 4) {
    // Gymnasium's info keys (forward_reward repeats reward_fwd there too)
    DeclareInfo({"reward_fwd", "reward_ctrl", "x_position", "y_position", "distance_from_origin", "x_velocity",
                 "y_velocity", "forward_reward"});
  }

 private:
  // [qpos without the root x, y; qvel]
  void Observe(double* obs) const override {
    for (int i = 2; i < nq(); ++i) obs[i - 2] = d()->qpos[i];
    for (int i = 0; i < nv(); ++i) obs[nq() - 2 + i] = d()->qvel[i];
  }

  void DoReset(std::mt19937_64& rng, double* obs) override {
    mj_resetData(m(), d());
    std::uniform_real_distribution<double> noise(-kResetNoise, kResetNoise);
    std::vector<double> qpos(nq()), qvel(nv());
    for (int i = 0; i < nq(); ++i) qpos[i] = m()->qpos0[i] + noise(rng);
    for (int i = 0; i < nv(); ++i) qvel[i] = noise(rng);
    SetQposQvel(qpos.data(), qvel.data());
    Observe(obs);
  }

  StepResult DoStep(const double* action, double* obs) override {
    const double x_before = d()->qpos[0], y_before = d()->qpos[1];
    StepResult result;
    result.unstable = !Simulate(action);
    const double x_velocity = (d()->qpos[0] - x_before) / spec().dt;
    const double ctrl_cost = kCtrlCostWeight * (action[0] * action[0] + action[1] * action[1]);
    result.reward = kForwardRewardWeight * x_velocity - ctrl_cost;
    const double x = d()->qpos[0], y = d()->qpos[1];
    double* terms = info();
    terms[0] = terms[7] = kForwardRewardWeight * x_velocity;
    terms[1] = -ctrl_cost;
    terms[2] = x;
    terms[3] = y;
    terms[4] = std::sqrt(x * x + y * y);
    terms[5] = x_velocity;
    terms[6] = (y - y_before) / spec().dt;
    Observe(obs);
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> MakeSwimmer(const std::string& model_dir) { return std::make_unique<Swimmer>(model_dir); }

}  // namespace copac::sim
