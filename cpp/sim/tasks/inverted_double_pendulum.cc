// Gymnasium 0.29.1 InvertedDoublePendulum-v4 on MuJoCo 2.2.
#include "sim/tasks/gymnasium_mujoco.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sim/mujoco_task.h"

namespace copac::sim {
namespace {

class InvertedDoublePendulum final : public MujocoTask {
 public:
  explicit InvertedDoublePendulum(const std::string& model_dir)
      : MujocoTask(
            SymmetricBoxSpec("InvertedDoublePendulum-v4", 11, std::numeric_limits<double>::infinity(), 1, 1.0, 1000),
            model_dir + "/inverted_double_pendulum.xml", 5) {}

 private:
  // [cart x, sin(hinges), cos(hinges), clip(qvel, +-10), clip(qfrc_constraint, +-10)]
  void Observe(double* obs) const override {
    const mjData* data = d();
    obs[0] = data->qpos[0];
    obs[1] = std::sin(data->qpos[1]);
    obs[2] = std::sin(data->qpos[2]);
    obs[3] = std::cos(data->qpos[1]);
    obs[4] = std::cos(data->qpos[2]);
    for (int i = 0; i < 3; ++i) obs[5 + i] = std::clamp(data->qvel[i], -10.0, 10.0);
    for (int i = 0; i < 3; ++i) obs[8 + i] = std::clamp(data->qfrc_constraint[i], -10.0, 10.0);
  }

  void DoReset(std::mt19937_64& rng, double* obs) override {
    mj_resetData(m(), d());
    std::uniform_real_distribution<double> uniform(-0.1, 0.1);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> qpos(nq()), qvel(nv());
    for (int i = 0; i < nq(); ++i) qpos[i] = m()->qpos0[i] + uniform(rng);
    for (int i = 0; i < nv(); ++i) qvel[i] = 0.1 * normal(rng);
    SetQposQvel(qpos.data(), qvel.data());
    Observe(obs);
  }

  StepResult DoStep(const double* action, double* obs) override {
    StepResult result;
    result.unstable = !Simulate(action);
    Observe(obs);
    // site 0 is the tip of the second pole
    const double x = d()->site_xpos[0], y = d()->site_xpos[2];
    const double dist_penalty = 0.01 * x * x + (y - 2.0) * (y - 2.0);
    const double v1 = d()->qvel[1], v2 = d()->qvel[2];
    const double vel_penalty = 1e-3 * v1 * v1 + 5e-3 * v2 * v2;
    result.reward = 10.0 - dist_penalty - vel_penalty;
    result.terminated = y <= 1.0;
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> MakeInvertedDoublePendulum(const std::string& model_dir) {
  return std::make_unique<InvertedDoublePendulum>(model_dir);
}

}  // namespace copac::sim
