#include "sim/mujoco_task.h"

#include <cstddef>
#include <cstring>
#include <fstream>

#include "sim/mujoco_guard.h"

namespace copac::sim {

mjModel* MujocoTask::LoadModel(const std::string& path) {
  InstallMujocoHandlers();
  if (!std::ifstream(path).good()) {
    throw ModelFileNotFound("model file not found: '" + path +
                            "' (run `python -m copac_cpp.assets` to install the task models)");
  }
  char error[1024] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (!model) throw MujocoError("cannot load '" + path + "': " + error);
  return model;
}

TaskSpec MujocoTask::WithDt(TaskSpec spec, const mjModel* model, int frame_skip) {
  spec.dt = model->opt.timestep * frame_skip;
  return spec;
}

MujocoTask::MujocoTask(TaskSpec spec, const std::string& model_path, int frame_skip)
    : MujocoTask(std::move(spec), LoadModel(model_path), frame_skip) {}

MujocoTask::MujocoTask(TaskSpec spec, mjModel* model, int frame_skip)
    : Task(WithDt(std::move(spec), model, frame_skip)), model_(model), frame_skip_(frame_skip) {
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw MujocoError("mj_makeData failed for task " + this->spec().id);
  for (int i = 0; i < 3; ++i) nominal_gravity_[i] = model_->opt.gravity[i];
  if (model_->nu != this->spec().act_dim) {
    throw MujocoError(this->spec().id + ": model has " + std::to_string(model_->nu) + " actuators, the task expects " +
                      std::to_string(this->spec().act_dim));
  }
}

void MujocoTask::ScaleGravity(double scale) {
  for (int i = 0; i < 3; ++i) model_->opt.gravity[i] = nominal_gravity_[i] * scale;
}

void MujocoTask::GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec> qvel) const {
  if (qpos.size() != model_->nq || qvel.size() != model_->nv) {
    throw std::invalid_argument("GetState expects qpos.size " + std::to_string(model_->nq) + " and qvel.size " +
                                std::to_string(model_->nv));
  }
  std::memcpy(qpos.data(), data_->qpos, sizeof(double) * model_->nq);
  std::memcpy(qvel.data(), data_->qvel, sizeof(double) * model_->nv);
}

bool MujocoTask::Simulate(const double* ctrl) {
  const bool stable = StepPhysics(ctrl);
  mj_rnePostConstraint(model_.get(), data_.get());
  return stable;
}

bool MujocoTask::StepPhysics(const double* ctrl) {
  mjData* data = data_.get();
  const int bad_before = data->warning[mjWARN_BADQPOS].number + data->warning[mjWARN_BADQVEL].number +
                         data->warning[mjWARN_BADQACC].number;
  std::memcpy(data->ctrl, ctrl, sizeof(double) * model_->nu);
  for (int i = 0; i < frame_skip_; ++i) mj_step(model_.get(), data);
  const int bad_after = data->warning[mjWARN_BADQPOS].number + data->warning[mjWARN_BADQVEL].number +
                        data->warning[mjWARN_BADQACC].number;
  return bad_after == bad_before;
}

void MujocoTask::SetQposQvel(const double* qpos, const double* qvel) {
  std::memcpy(data_->qpos, qpos, sizeof(double) * model_->nq);
  std::memcpy(data_->qvel, qvel, sizeof(double) * model_->nv);
  mj_forward(model_.get(), data_.get());
}

void MujocoTask::DoSetState(const double* qpos, const double* qvel, double* obs) {
  SetQposQvel(qpos, qvel);
  Observe(obs);
}

namespace {
// mjData starts with plain sizes, diagnostics, time and energy, then the buffer pointers
constexpr size_t kDataHeaderBytes = offsetof(mjData, buffer);
}  // namespace

void MujocoTask::SerializeState(nn::BinaryWriter& out) const {
  out.WriteU64(kDataHeaderBytes);
  out.WriteU64(static_cast<uint64_t>(data_->nbuffer));
  out.WriteRaw(data_.get(), kDataHeaderBytes);
  out.WriteRaw(data_->buffer, data_->nbuffer);
}

void MujocoTask::DeserializeState(nn::BinaryReader& in) {
  const uint64_t header = in.ReadU64(), buffer = in.ReadU64();
  if (header != kDataHeaderBytes || buffer != static_cast<uint64_t>(data_->nbuffer)) {
    throw std::runtime_error(in.context() +
                             ": MuJoCo state layout differs (saved by another MuJoCo "
                             "build or model)");
  }
  std::string bytes(header, '\0');
  in.ReadRaw(bytes.data(), header);
  mjData saved_header;
  std::memcpy(&saved_header, bytes.data(), header);
  const mjData* saved = &saved_header;
  if (saved->nstack != data_->nstack || saved->nbuffer != data_->nbuffer) {
    throw std::runtime_error(in.context() + ": MuJoCo state sizes differ from this model's");
  }
  // the counters index the buffer's arrays on the next step: a crafted value would let MuJoCo
  // write outside them, so each must lie in the range this model allows
  auto check = [&in](bool ok, const char* field, double value) {
    if (!ok) {
      throw std::runtime_error(in.context() + ": MuJoCo state field " + field + " is out of range (" +
                               std::to_string(value) + ")");
    }
  };
  check(saved->pstack >= 0 && saved->pstack <= saved->nstack, "pstack", saved->pstack);
  check(saved->maxuse_stack >= 0 && saved->maxuse_stack <= saved->nstack, "maxuse_stack", saved->maxuse_stack);
  check(saved->maxuse_con >= 0 && saved->maxuse_con <= model_->nconmax, "maxuse_con", saved->maxuse_con);
  check(saved->maxuse_efc >= 0 && saved->maxuse_efc <= model_->njmax, "maxuse_efc", saved->maxuse_efc);
  check(saved->solver_iter >= 0 && saved->solver_iter <= mjNSOLVER, "solver_iter", saved->solver_iter);
  check(saved->solver_nnz >= 0, "solver_nnz", saved->solver_nnz);
  check(saved->ncon >= 0 && saved->ncon <= model_->nconmax, "ncon", saved->ncon);
  check(saved->nefc >= 0 && saved->nefc <= model_->njmax, "nefc", saved->nefc);
  check(saved->ne >= 0 && saved->nf >= 0 && 1L * saved->ne + saved->nf <= saved->nefc, "ne + nf",
        1L * saved->ne + saved->nf);
  check(std::isfinite(saved->time), "time", saved->time);
  in.ReadRaw(data_->buffer, data_->nbuffer);
  std::memcpy(data_.get(), &saved_header, header);
}

namespace {
int IdOrThrow(const mjModel* m, int type, const char* kind, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw MujocoError(std::string("model has no ") + kind + " named '" + name + "'");
  return id;
}
}  // namespace

int MujocoTask::BodyId(const char* name) const { return IdOrThrow(m(), mjOBJ_BODY, "body", name); }
int MujocoTask::SiteId(const char* name) const { return IdOrThrow(m(), mjOBJ_SITE, "site", name); }
int MujocoTask::JointId(const char* name) const { return IdOrThrow(m(), mjOBJ_JOINT, "joint", name); }

}  // namespace copac::sim
