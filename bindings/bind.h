// Declarations shared by the binding files.
#pragma once

#include <string>

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "base/settings_record.h"
#include "nn/binary_io.h"

namespace copac::sim {
class Task;
}  // namespace copac::sim

namespace copac::bindings {

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;
using FloatArray = pybind11::array_t<float, pybind11::array::c_style | pybind11::array::forcecast>;

// A 1-D float64 array as an Eigen vector (no copy); ValueError naming `what` otherwise.
inline Eigen::Map<const Eigen::VectorXd> Vector1d(const DoubleArray& a, const char* what) {
  if (a.ndim() != 1) throw pybind11::value_error(std::string(what) + " should be a 1-D array");
  return {a.data(), a.shape(0)};
}

// A float32 setting as the decimal it was written as (5e-3, not 0.004999999888), for config files.
inline double Decimal(float value) { return SettingsRecord::Decimal(value); }

// A settings struct's Record() as a dict, a dotted name ("model.lr") as a nested dict.
pybind11::dict RecordToDict(const SettingsRecord& record);

// Adds the last step's named terms of `task` to a step's info dict, under the peer's names:
// Gymnasium's keys as they are; for a MyoSuite task (its terms include "dense") MyoSuite's
// env_info layout: rwd_dict, rwd_dense, rwd_sparse, solved, done and time at the top level.
void AddTaskInfo(const sim::Task& task, pybind11::dict& info);

// copy.copy and copy.deepcopy of a bound value type through its C++ copy constructor (the
// settings structs), added to the class `name` already bound in `m`.
template <typename T>
void AddCopy(pybind11::module_& m, const char* name) {
  pybind11::object cls = m.attr(name);
  cls.attr("__copy__") = pybind11::cpp_function([](const T& self) { return T(self); }, pybind11::is_method(cls),
                                                pybind11::name("__copy__"));
  cls.attr("__deepcopy__") =
      pybind11::cpp_function([](const T& self, pybind11::dict) { return T(self); }, pybind11::is_method(cls),
                             pybind11::name("__deepcopy__"), pybind11::arg("memo"));
}

// f() with the GIL released (the long C++ calls: training, fits, episodes), its C++ result returned
// once the GIL is held again.
template <typename F>
auto WithoutGil(F&& f) {
  pybind11::gil_scoped_release release;
  return f();
}

// pickle (so also copy.copy and copy.deepcopy) of a type with Serialize(BinaryWriter&) const and a
// static Deserialize(BinaryReader&): the bytes its save writes, every parameter bit for bit. `what`
// names the type in the error of a truncated or overlong state.
template <typename T>
auto SerializedPickle(const char* what) {
  return pybind11::pickle(
      [](const T& self) {
        nn::BinaryWriter out;
        self.Serialize(out);
        return pybind11::bytes(out.bytes());
      },
      [what](const pybind11::bytes& state) {
        nn::BinaryReader in(std::string(state), std::string("pickled ") + what);
        T value = T::Deserialize(in);
        in.ExpectEnd();
        return value;
      });
}

// The terms every SAC-style update reports (rl::SacUpdateStats, rl::CqlUpdateStats, a trainer
// chunk's means), added to d under their field names.
template <typename Stats>
void AddSacLosses(pybind11::dict& d, const Stats& s) {
  d["critic_loss"] = s.critic_loss;
  d["actor_loss"] = s.actor_loss;
  d["alpha"] = s.alpha;
  d["entropy"] = s.entropy;
}

// What the SAC and CQL-SAC learners (rl::Sac, rl::Cql) show alike: the entropy temperature, the
// update count, the settings and copies of the actor and the two critics.
template <typename Learner, typename... Options>
void DefActorCriticAccessors(pybind11::class_<Learner, Options...>& cls) {
  cls.def_property_readonly("alpha", &Learner::alpha)
      .def_property_readonly("updates", &Learner::updates)
      .def_property_readonly("settings", &Learner::settings)
      .def(
          "actor_net", [](Learner& s) { return s.actor().net(); }, "a copy of the actor MLP (outputs [mean, log_std])")
      .def(
          "critic_net",
          [](Learner& s, int i) {
            if (i < 0 || i > 1) throw pybind11::index_error("critic index should be 0 or 1");
            return s.critic(i);
          },
          pybind11::arg("index"), "a copy of critic 0 or 1");
}

void BindNn(pybind11::module_& m);
void BindSim(pybind11::module_& m);
void BindRl(pybind11::module_& m);
void BindCopac(pybind11::module_& m);
void BindAgent(pybind11::module_& m);
void BindOracle(pybind11::module_& m);
void BindMbpo(pybind11::module_& m);
void BindCql(pybind11::module_& m);
void BindRender(pybind11::module_& m);

}  // namespace copac::bindings
