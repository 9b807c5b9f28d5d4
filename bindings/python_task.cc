#include "python_task.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "bind.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

py::object Attr(const py::handle& task, const char* name) {
  if (!py::hasattr(task, name)) {
    throw py::type_error(std::string("a Python task needs the attribute '") + name +
                         "' (id, obs_dim, act_low, act_high, max_episode_steps, reset, step: see "
                         "copac_cpp.tasks.GymnasiumTask)");
  }
  return task.attr(name);
}

// A 1-D array of numbers the task reports (its action or observation box).
std::vector<double> Values(const py::handle& value, const std::string& what) {
  DoubleArray a = DoubleArray::ensure(value);
  if (!a || a.ndim() != 1) throw py::value_error(what + " should be a 1-D array of numbers");
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

int Int(const py::handle& value, const std::string& what) {
  try {
    return py::cast<int>(value);
  } catch (const py::cast_error&) {
    throw py::type_error(what + " should be an int, got " + std::string(py::str(py::type::of(value))));
  }
}

sim::TaskSpec SpecOf(const py::handle& task) {
  sim::TaskSpec spec;
  spec.id = py::str(Attr(task, "id"));
  const std::string name = "Python task " + spec.id;
  spec.obs_dim = Int(Attr(task, "obs_dim"), name + ".obs_dim");
  spec.act_low = Values(Attr(task, "act_low"), name + ".act_low");
  spec.act_high = Values(Attr(task, "act_high"), name + ".act_high");
  spec.act_dim = static_cast<int>(spec.act_low.size());
  spec.max_episode_steps = Int(Attr(task, "max_episode_steps"), name + ".max_episode_steps");
  if (spec.obs_dim < 1) throw py::value_error(name + ".obs_dim should be >= 1, got " + std::to_string(spec.obs_dim));
  if (spec.act_dim < 1 || spec.act_high.size() != spec.act_low.size()) {
    throw py::value_error(name + ".act_low and .act_high should have the same size >= 1, got " +
                          std::to_string(spec.act_low.size()) + " and " + std::to_string(spec.act_high.size()));
  }
  for (int j = 0; j < spec.act_dim; ++j) {
    if (!(std::isfinite(spec.act_low[j]) && std::isfinite(spec.act_high[j]) && spec.act_low[j] < spec.act_high[j])) {
      throw py::value_error(name + ": the action box should be finite with act_low < act_high; entry " +
                            std::to_string(j) + " is [" + std::to_string(spec.act_low[j]) + ", " +
                            std::to_string(spec.act_high[j]) + "]");
    }
  }
  if (spec.max_episode_steps < 1) {
    throw py::value_error(name + ".max_episode_steps should be >= 1, got " + std::to_string(spec.max_episode_steps));
  }
  const double inf = std::numeric_limits<double>::infinity();
  spec.obs_low.assign(spec.obs_dim, -inf);
  spec.obs_high.assign(spec.obs_dim, inf);
  for (auto [field, box] : {std::pair{"obs_low", &spec.obs_low}, std::pair{"obs_high", &spec.obs_high}}) {
    if (!py::hasattr(task, field)) continue;
    *box = Values(task.attr(field), name + "." + field);
    if (static_cast<int>(box->size()) != spec.obs_dim) {
      throw py::value_error(name + "." + field + ".size should be obs_dim = " + std::to_string(spec.obs_dim) +
                            ", got " + std::to_string(box->size()));
    }
  }
  if (py::hasattr(task, "dt")) spec.dt = py::cast<double>(task.attr("dt"));
  if (py::hasattr(task, "obs_float32")) spec.obs_float32 = py::cast<bool>(task.attr("obs_float32"));
  for (const char* method : {"reset", "step"}) {
    if (!PyCallable_Check(Attr(task, method).ptr())) throw py::type_error(name + "." + method + " is not callable");
  }
  return spec;
}

// Adds where a Python exception came from to it (PEP 678), keeping its type and message.
void AddNote(const py::error_already_set& e, const std::string& note) {
  const py::object& value = e.value();
  if (!value || !py::hasattr(value, "add_note")) return;
  try {
    value.attr("add_note")(note);
  } catch (py::error_already_set&) {
    // a note is a courtesy; the original exception is what matters
  }
}

}  // namespace

PythonTask::PythonTask(py::object task) : sim::Task(SpecOf(task)), task_(std::move(task)) {}

PythonTask::~PythonTask() {
  // the agent may be destroyed where the GIL was released, and after the interpreter is gone
  if (!Py_IsInitialized()) {
    task_.release();
    return;
  }
  py::gil_scoped_acquire gil;
  task_ = py::object();
}

void PythonTask::ReadObservation(const py::handle& value, const char* call, double* obs) const {
  const sim::TaskSpec& spec = this->spec();
  DoubleArray a = DoubleArray::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != spec.obs_dim) {
    throw py::value_error(spec.id + "." + call + " should return an observation of " + std::to_string(spec.obs_dim) +
                          " numbers, got " + std::string(py::str(py::repr(value))).substr(0, 200));
  }
  for (int i = 0; i < spec.obs_dim; ++i) {
    if (!std::isfinite(a.data()[i])) {
      throw py::value_error(spec.id + "." + call + " returned obs[" + std::to_string(i) +
                            "] = " + std::to_string(a.data()[i]) + ", not finite");
    }
    obs[i] = a.data()[i];
  }
}

void PythonTask::DoReset(std::mt19937_64& rng, double* obs) {
  const uint64_t seed = rng();
  py::gil_scoped_acquire gil;
  py::object result;
  try {
    result = task_.attr("reset")(seed);
  } catch (py::error_already_set& e) {
    AddNote(e, "raised by " + spec().id + ".reset(seed), called from C++ (an M-hat episode's start)");
    throw;
  }
  ReadObservation(result, "reset", obs);
}

sim::StepResult PythonTask::DoStep(const double* action, double* obs) {
  const sim::TaskSpec& spec = this->spec();
  py::gil_scoped_acquire gil;
  py::array_t<double> a(spec.act_dim);
  std::copy_n(action, spec.act_dim, a.mutable_data());
  py::object result;
  try {
    result = task_.attr("step")(a);
  } catch (py::error_already_set& e) {
    AddNote(e, "raised by " + spec.id + ".step(action), called from C++ (an M-hat step)");
    throw;
  }
  if (!py::isinstance<py::tuple>(result) || py::len(result) < 4) {
    throw py::type_error(spec.id + ".step should return (obs, reward, terminated, truncated, info), got " +
                         std::string(py::str(py::repr(result))).substr(0, 200));
  }
  const py::tuple t = result.cast<py::tuple>();
  ReadObservation(t[0], "step", obs);
  sim::StepResult r;
  try {
    r.reward = py::cast<double>(t[1]);
  } catch (const py::cast_error&) {
    throw py::type_error(spec.id + ".step returned a reward of type " + std::string(py::str(py::type::of(t[1]))) +
                         ", not a number");
  }
  if (!std::isfinite(r.reward)) {
    throw py::value_error(spec.id + ".step returned reward " + std::to_string(r.reward) + ", not finite");
  }
  const int terminated = PyObject_IsTrue(t[2].ptr()), truncated = PyObject_IsTrue(t[3].ptr());
  if (terminated < 0 || truncated < 0) throw py::error_already_set();
  r.terminated = terminated != 0;
  r.truncated = truncated != 0;  // the Python task's own limit; the base class adds max_episode_steps
  return r;
}

void PythonTask::GetState(Eigen::Ref<sim::Vec>, Eigen::Ref<sim::Vec>) const {
  throw std::logic_error(spec().id + " is a Python task: it has no physical state to read from C++");
}

void PythonTask::DoSetState(const double*, const double*, double*) {
  throw std::logic_error(spec().id +
                         " is a Python task: it has no physical state to set from C++ (M-hat starts "
                         "from resets)");
}

void PythonTask::SerializeState(nn::BinaryWriter&) const {
  throw std::logic_error(spec().id + " is a Python task: its state cannot be saved from C++");
}

void PythonTask::DeserializeState(nn::BinaryReader&) {
  throw std::logic_error(spec().id + " is a Python task: its state cannot be loaded from C++");
}

}  // namespace copac::bindings
