// Python face of cpp/sim: tasks created by id, stepped with numpy arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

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
    throw py::value_error(std::string(what) + " should be a 1-D array, got " +
                          std::to_string(array.ndim()) + " dimensions");
  }
  return {array.data(), array.shape(0)};
}

Vec ToVec(const std::vector<double>& v) { return Eigen::Map<const Vec>(v.data(), v.size()); }

}  // namespace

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
      .def("reset",
           [](sim::Task& t, uint64_t seed) {
             Vec obs(t.spec().obs_dim);
             t.Reset(seed, obs);
             return obs;
           },
           py::arg("seed"), "starts an episode; returns the first observation")
      .def("step",
           [](sim::Task& t, const DoubleArray& action) {
             Vec obs(t.spec().obs_dim);
             const sim::StepResult r = t.Step(AsVector(action, "action"), obs);
             py::dict info;
             if (r.unstable) info["unstable"] = true;
             return py::make_tuple(obs, r.reward, r.terminated, r.truncated, info);
           },
           py::arg("action"),
           "-> (obs, reward, terminated, truncated, info); info['unstable'] marks a step where "
           "MuJoCo reset a bad state (the episode is then truncated)")
      .def("get_state",
           [](const sim::Task& t) {
             Vec qpos(t.nq()), qvel(t.nv());
             t.GetState(qpos, qvel);
             return py::make_tuple(qpos, qvel);
           },
           "-> (qpos, qvel)")
      .def("set_state",
           [](sim::Task& t, const DoubleArray& qpos, const DoubleArray& qvel) {
             Vec obs(t.spec().obs_dim);
             t.SetState(AsVector(qpos, "qpos"), AsVector(qvel, "qvel"), obs);
             return obs;
           },
           py::arg("qpos"), py::arg("qvel"), "puts the task in a state; returns its observation")
      .def("set_perturbation",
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
      .def_property_readonly("target", [](const sim::MyoTask& t) { return t.target(); },
                             "elbow: [target angle]; hand: five fingertip targets (15)")
      .def("set_target",
           [](sim::MyoTask& t, const DoubleArray& target) {
             Vec obs(t.spec().obs_dim);
             t.SetTarget(AsVector(target, "target"), obs);
             return obs;
           },
           py::arg("target"), "sets the target; returns the observation")
      .def_property_readonly("activation", [](const sim::MyoTask& t) { return t.activation(); },
                             "muscle activation state (mjData.act)")
      .def("set_activation",
           [](sim::MyoTask& t, const DoubleArray& act) {
             Vec obs(t.spec().obs_dim);
             t.SetActivation(AsVector(act, "act"), obs);
             return obs;
           },
           py::arg("act"), "sets the activation state; returns the observation");
  // pybind11 returns the most derived registered type, so the concrete tasks are registered too
  py::class_<sim::MyoElbowPose, sim::MyoTask>(m, "MyoElbowPose");
  py::class_<sim::MyoHandReach, sim::MyoTask>(m, "MyoHandReach");

  m.def("make_cpp_task", &sim::MakeTask, py::arg("task_id"), py::arg("model_root"),
        "creates a C++ task by id; model_root holds gymnasium/ and myosuite/ model files");
  m.def("cpp_task_ids", &sim::TaskIds);
  m.def("default_model_root", &sim::DefaultModelRoot);
}

}  // namespace copac::bindings
