#include "sim/tasks/myo_task.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace copac::sim {

double MyoTask::MuscleCommand(double action) { return 1.0 / (1.0 + std::exp(-5.0 * (action - 0.5))); }

MyoTask::MyoTask(TaskSpec spec, const std::string& model_path)
    : MujocoTask(std::move(spec), model_path, 10), ctrl_(m()->nu) {
  for (int i = 0; i < m()->nu; ++i) is_muscle_.push_back(m()->actuator_dyntype[i] == mjDYN_MUSCLE);
}

bool MyoTask::Actuate(const double* action) {
  for (int i = 0; i < m()->nu; ++i) ctrl_[i] = is_muscle_[i] ? MuscleCommand(action[i]) : action[i];
  const bool stable = StepPhysics(ctrl_.data());
  mj_forward(m(), d());
  return stable;
}

void MyoTask::ResetTo(const double* qpos) {
  mj_resetData(m(), d());
  std::vector<double> zero_qvel(nv(), 0.0);
  SetQposQvel(qpos, zero_qvel.data());
}

int MyoTask::ObserveJoints(double* obs) const {
  const double dt = spec().dt;
  for (int i = 0; i < nq(); ++i) obs[i] = d()->qpos[i];
  for (int i = 0; i < nv(); ++i) obs[nq() + i] = d()->qvel[i] * dt;
  return nq() + nv();
}

void MyoTask::ObserveActivation(double* obs) const {
  std::memcpy(obs + spec().obs_dim - na(), d()->act, sizeof(double) * na());
}

void MyoTask::CheckObsSize(const Eigen::Ref<Vec>& obs) const {
  if (obs.size() != spec().obs_dim) {
    throw std::invalid_argument("obs.size should be " + std::to_string(spec().obs_dim) + ", got " +
                                std::to_string(obs.size()));
  }
}

std::vector<double> MyoTask::activation() const { return {d()->act, d()->act + na()}; }

void MyoTask::SetActivation(const Eigen::Ref<const Vec>& act, Eigen::Ref<Vec> obs) {
  CheckVector(act, na(), "act");
  CheckObsSize(obs);
  std::memcpy(d()->act, act.data(), sizeof(double) * na());
  mj_forward(m(), d());
  Observe(obs.data());
}

void MyoTask::SetTarget(const Eigen::Ref<const Vec>& target, Eigen::Ref<Vec> obs) {
  CheckVector(target, target_size(), "target");
  CheckObsSize(obs);
  StoreTarget(target.data());
  Observe(obs.data());
}

StepResult MyoTask::ScoreDistance(double dist, double bonus, bool solved, bool far, std::optional<double> act_reg) {
  StepResult result;
  result.reward = -dist + 4.0 * bonus - act_reg.value_or(0.0) - (far ? 50.0 : 0.0);
  result.terminated = far;
  double* terms = info();
  *terms++ = -dist;
  *terms++ = bonus;
  *terms++ = far ? -1.0 : 0.0;
  if (act_reg) *terms++ = -*act_reg;
  *terms++ = -dist;
  *terms++ = solved ? 1.0 : 0.0;
  *terms++ = far ? 1.0 : 0.0;
  *terms++ = result.reward;
  *terms = d()->time;
  return result;
}

void MyoTask::SerializeState(nn::BinaryWriter& out) const {
  MujocoTask::SerializeState(out);
  const std::vector<double> t = target();
  out.WriteU64(t.size());
  out.WriteDoubles(t.data(), t.size());
}

void MyoTask::DeserializeState(nn::BinaryReader& in) {
  MujocoTask::DeserializeState(in);
  if (in.ReadU64() != static_cast<uint64_t>(target_size())) {
    throw std::runtime_error(in.context() + ": target size differs");
  }
  std::vector<double> t(target_size());
  in.ReadDoubles(t.data(), t.size());
  StoreTarget(t.data());
}

}  // namespace copac::sim
