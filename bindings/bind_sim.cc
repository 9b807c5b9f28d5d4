// Python face of cpp/sim: tasks created by id, stepped with numpy arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>

#include "bind.h"
#include "sim/mujoco_guard.h"
#include "sim/registry.h"
#include "sim/tasks/myo_elbow_pose.h"
#include "sim/tasks/myo_hand_reach.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

using sim::Vec;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A 1-D view of a numpy vector; the task checks its length and finiteness.
Eigen::Map<const Vec> AsVector(const DoubleArray& array, const char* what) {
  if (array.ndim() != 1) {
    throw py::value_error(std::string(what) + " should be a 1-D array, got " + std::to_string(array.ndim()) +
                          " dimensions");
  }
  return {array.data(), array.shape(0)};
}

Vec ToVec(const std::vector<double>& v) { return Eigen::Map<const Vec>(v.data(), v.size()); }

py::bytes TaskStateBytes(const sim::Task& t) {
  nn::BinaryWriter out;
  t.SaveState(out);
  return py::bytes(out.bytes());
}

bool IsMyoSuiteFlag(const std::string& name) { return name == "solved" || name == "done"; }

// A MyoTask setter as Python sees it: set(values) -> the observation of the state it leaves; `what`
// names the argument in a shape error.
template <void (sim::MyoTask::*Set)(const Eigen::Ref<const Vec>&, Eigen::Ref<Vec>)>
auto SetThenObserve(const char* what) {
  return [what](sim::MyoTask& t, const DoubleArray& values) {
    Vec obs(t.spec().obs_dim);
    (t.*Set)(AsVector(values, what), obs);
    return obs;
  };
}

}  // namespace

void AddTaskInfo(const sim::Task& task, py::dict& info) {
  const std::vector<std::string>& names = task.info_names();
  const Vec& values = task.info_values();
  const bool myosuite = std::find(names.begin(), names.end(), "dense") != names.end();
  if (!myosuite) {
    for (size_t i = 0; i < names.size(); ++i) info[py::str(names[i])] = values[static_cast<Eigen::Index>(i)];
    return;
  }
  py::dict rwd_dict;
  for (size_t i = 0; i < names.size(); ++i) {
    const double v = values[static_cast<Eigen::Index>(i)];
    if (names[i] == "time") {
      info["time"] = v;
      continue;
    }
    if (IsMyoSuiteFlag(names[i])) {
      rwd_dict[py::str(names[i])] = v != 0.0;
      info[py::str(names[i])] = v != 0.0;
    } else {
      rwd_dict[py::str(names[i])] = v;
    }
    if (names[i] == "dense") info["rwd_dense"] = v;
    if (names[i] == "sparse") info["rwd_sparse"] = v;
  }
  info["rwd_dict"] = rwd_dict;
}

void BindSim(py::module_& m) {
  py::register_exception<sim::ModelFileNotFound>(m, "ModelFileNotFound", PyExc_FileNotFoundError);
  py::register_exception<sim::MujocoError>(m, "MujocoError", PyExc_RuntimeError);

  py::class_<sim::Task>(m, "Task", "One episodic world MDP with Gymnasium semantics.")
      .def_property_readonly("id", [](const sim::Task& t) { return t.spec().id; })
      .def_property_readonly("obs_dim", [](const sim::Task& t) { return t.spec().obs_dim; })
      .def_property_readonly("act_dim", [](const sim::Task& t) { return t.spec().act_dim; })
      .def_property_readonly("act_low", [](const sim::Task& t) { return ToVec(t.spec().act_low); })
      .def_property_readonly("act_high", [](const sim::Task& t) { return ToVec(t.spec().act_high); })
      .def_property_readonly("obs_low", [](const sim::Task& t) { return ToVec(t.spec().obs_low); })
      .def_property_readonly("obs_high", [](const sim::Task& t) { return ToVec(t.spec().obs_high); })
      .def_property_readonly("max_episode_steps", [](const sim::Task& t) { return t.spec().max_episode_steps; })
      .def_property_readonly("dt", [](const sim::Task& t) { return t.spec().dt; })
      .def_property_readonly("obs_float32", [](const sim::Task& t) { return t.spec().obs_float32; })
      .def_property_readonly("nq", &sim::Task::nq)
      .def_property_readonly("nv", &sim::Task::nv)
      .def_property_readonly("elapsed_steps", &sim::Task::elapsed_steps)
      .def(
          "reset",
          [](sim::Task& t, uint64_t seed) {
            Vec obs(t.spec().obs_dim);
            t.Reset(seed, obs);
            return obs;
          },
          py::arg("seed"), "starts an episode; returns the first observation")
      .def(
          "step",
          [](sim::Task& t, const DoubleArray& action) {
            Vec obs(t.spec().obs_dim);
            const sim::StepResult r = t.Step(AsVector(action, "action"), obs);
            py::dict info;
            AddTaskInfo(t, info);
            if (r.unstable) info["unstable"] = true;
            return py::make_tuple(obs, r.reward, r.terminated, r.truncated, info);
          },
          py::arg("action"),
          "-> (obs, reward, terminated, truncated, info); info holds the step's reward terms under the "
          "peer's names (Gymnasium's reward_dist, reward_ctrl, ...; MyoSuite's rwd_dict, rwd_dense, "
          "rwd_sparse, solved, done, time); info['unstable'] marks a step where MuJoCo reset a bad state "
          "(the episode is then truncated)")
      .def_property_readonly("info_names", &sim::Task::info_names, "the names of the step's reward terms")
      .def_property_readonly("episode_active", &sim::Task::episode_active)
      .def("set_time_limit", &sim::Task::SetTimeLimit, py::arg("max_episode_steps"),
           "the step that reaches max_episode_steps is truncated (from the next step on); "
           "Task.NO_TIME_LIMIT leaves truncation to the caller")
      .def_property_readonly_static("NO_TIME_LIMIT", [](py::object) { return sim::Task::kNoTimeLimit; })
      .def("continue_episode", &sim::Task::ContinueEpisode,
           "re-opens an episode that ended so that step goes on from its last state (Gymnasium's envs "
           "step on when asked to); the step counter keeps counting")
      .def("save_state", &TaskStateBytes,
           "-> bytes: the episode clock, the reset RNG and the simulator's whole state (not the perturbation "
           "nor the time limit); load_state on a task of the same id continues bit for bit")
      .def(
          "load_state",
          [](sim::Task& t, const py::bytes& state) {
            nn::BinaryReader in(std::string(state), t.spec().id + " state");
            t.LoadState(in);
            in.ExpectEnd();
          },
          py::arg("state"))
      // pickle, copy and deepcopy: the task rebuilt by id from the installed model files, then its
      // perturbation, time limit and state restored (copac_cpp.tasks.restore_task)
      .def("__reduce__",
           [](const sim::Task& t) {
             py::object restore = py::module_::import("copac_cpp.tasks").attr("restore_task");
             py::dict perturbation(py::arg("gravity_scale") = t.perturbation().gravity_scale,
                                   py::arg("obs_scale") = t.perturbation().obs_scale);
             return py::make_tuple(
                 restore, py::make_tuple(t.spec().id, TaskStateBytes(t), perturbation, t.spec().max_episode_steps));
           })
      .def(
          "get_state",
          [](const sim::Task& t) {
            Vec qpos(t.nq()), qvel(t.nv());
            t.GetState(qpos, qvel);
            return py::make_tuple(qpos, qvel);
          },
          "-> (qpos, qvel)")
      .def(
          "set_state",
          [](sim::Task& t, const DoubleArray& qpos, const DoubleArray& qvel) {
            Vec obs(t.spec().obs_dim);
            t.SetState(AsVector(qpos, "qpos"), AsVector(qvel, "qvel"), obs);
            return obs;
          },
          py::arg("qpos"), py::arg("qvel"), "puts the task in a state; returns its observation")
      .def(
          "set_perturbation",
          [](sim::Task& t, double gravity_scale, double obs_scale) {
            t.SetPerturbation(sim::Perturbation{gravity_scale, obs_scale});
          },
          py::arg("gravity_scale") = 1.0, py::arg("obs_scale") = 1.0,
          "a sim-to-real perturbation from the next step on: gravity and every observation scaled")
      .def_property_readonly("perturbation", [](const sim::Task& t) {
        return py::dict(py::arg("gravity_scale") = t.perturbation().gravity_scale,
                        py::arg("obs_scale") = t.perturbation().obs_scale);
      });

  py::class_<sim::MyoTask, sim::Task>(m, "MyoTask", "A MyoSuite muscle task: also target and activation.")
      .def_property_readonly("na", &sim::MyoTask::na)
      .def_property_readonly(
          "target", [](const sim::MyoTask& t) { return t.target(); },
          "elbow: [target angle]; hand: five fingertip targets (15)")
      .def("set_target", SetThenObserve<&sim::MyoTask::SetTarget>("target"), py::arg("target"),
           "sets the target; returns the observation")
      .def_property_readonly(
          "activation", [](const sim::MyoTask& t) { return t.activation(); }, "muscle activation state (mjData.act)")
      .def("set_activation", SetThenObserve<&sim::MyoTask::SetActivation>("act"), py::arg("act"),
           "sets the activation state; returns the observation");
  // pybind11 returns the most derived registered type, so the concrete tasks are registered too
  py::class_<sim::MyoElbowPose, sim::MyoTask>(m, "MyoElbowPose");
  py::class_<sim::MyoHandReach, sim::MyoTask>(m, "MyoHandReach");

  m.def("make_cpp_task", &sim::MakeTask, py::arg("task_id"), py::arg("model_root"),
        "creates a C++ task by id; model_root holds gymnasium/ and myosuite/ model files");
  m.def("cpp_task_ids", &sim::TaskIds);
  m.def("default_model_root", &sim::DefaultModelRoot);
}

}  // namespace copac::bindings
