// Gymnasium 0.29.1 Pendulum-v1, analytic (g = 10).
#pragma once

#include "sim/task.h"

namespace copac::sim {

class Pendulum : public Task {
 public:
  Pendulum();
  int nq() const override { return 1; }
  int nv() const override { return 1; }
  void GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec> qvel) const override;

 private:
  void DoReset(std::mt19937_64& rng, double* obs) override;
  StepResult DoStep(const double* action, double* obs) override;
  void DoSetState(const double* qpos, const double* qvel, double* obs) override;
  void SerializeState(nn::BinaryWriter& out) const override;
  void DeserializeState(nn::BinaryReader& in) override;
  void Observe(double* obs) const;
  void ScaleGravity(double scale) override;

  double theta_ = 0.0;
  double theta_dot_ = 0.0;
  double gravity_;
};

}  // namespace copac::sim
