// Python face of cpp/brain, cpp/safety and cpp/copac: brains are built inside the coprocessor
// MDPs (or a StimulatedBrain), so stimulation can reach them only through the envelope.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "brain/mlp_brain.h"
#include "brain/mrnn_brain.h"
#include "copac/brain_model.h"
#include "copac/coprocessor.h"
#include "python_task.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::unique_ptr<brain::Brain> MakeMlpBrain(const sim::TaskSpec& spec, const nn::Mlp& actor, double lesion,
                                           uint64_t injury_seed, int stim_dim, uint64_t stim_seed) {
  return std::make_unique<brain::MlpBrain>(actor, spec.act_low, spec.act_high,
                                           brain::MlpBrainSettings{lesion, injury_seed, stim_dim, stim_seed});
}

std::unique_ptr<brain::Brain> MakeMrnnBrain(const sim::TaskSpec& spec, const brain::ModularRnn& rnn,
                                            const brain::ElectrodeSettings& electrodes) {
  return std::make_unique<brain::MrnnBrain>(rnn, spec.act_low, spec.act_high, electrodes);
}

py::tuple StepTuple(const CoprocessorStep& s, sim::Vec obs, sim::Vec action, sim::Vec applied, long events) {
  py::dict info;
  info["world_action"] = action;
  info["applied_stimulation"] = applied;
  info["envelope_changed"] = s.envelope.changed;
  info["envelope_events"] = events;
  if (s.result.unstable) info["unstable"] = true;
  return py::make_tuple(obs, s.result.reward, s.result.terminated, s.result.truncated, info);
}

// inspection of whichever brain sits behind the envelope
py::dict BrainState(const brain::Brain& b) {
  py::dict d;
  d["stim_dim"] = b.stim_dim();
  if (auto* mlp = dynamic_cast<const brain::MlpBrain*>(&b)) {
    d["kind"] = "mlp";
    d["stim_units"] = mlp->stim_units();
    d["lesion_mask"] = nn::Matrix(mlp->lesion_mask());
  } else if (auto* rnn = dynamic_cast<const brain::MrnnBrain*>(&b)) {
    d["kind"] = "mrnn";
    d["electrode_weights"] = nn::Matrix(rnn->electrodes().weights());
    d["unit_mask"] = Eigen::VectorXf(rnn->rnn().unit_mask());
    d["connection_mask"] = nn::Matrix(rnn->rnn().connection_mask());
    d["state"] = Eigen::VectorXf(rnn->state());
    d["rates"] = Eigen::VectorXf(rnn->rates());
    d["current"] = Eigen::VectorXf(rnn->current());
  }
  return d;
}

}  // namespace

void BindCopac(py::module_& m) {
  py::class_<safety::EnvelopeSettings>(m, "EnvelopeSettings", "The stimulation safety envelope.")
      .def(py::init([](double amplitude, double max_slew, double charge_budget) {
             safety::EnvelopeSettings s{amplitude, max_slew, charge_budget};
             s.Validate();
             return s;
           }),
           py::arg("amplitude") = 5.0, py::arg("max_slew") = 0.0, py::arg("charge_budget") = 0.0)
      .def_readonly("amplitude", &safety::EnvelopeSettings::amplitude)
      .def_readonly("max_slew", &safety::EnvelopeSettings::max_slew)
      .def_readonly("charge_budget", &safety::EnvelopeSettings::charge_budget);

  py::class_<brain::ElectrodeSettings>(m, "ElectrodeSettings")
      .def(py::init([](int count, double sigma, double decay) {
             brain::ElectrodeSettings s{count, sigma, decay};
             s.Validate();
             return s;
           }),
           py::arg("count"), py::arg("sigma"), py::arg("decay"))
      .def_static("preset", &brain::ElectrodePreset, py::arg("name"), py::arg("stim_dim"))
      .def_readonly("count", &brain::ElectrodeSettings::count)
      .def_readonly("sigma", &brain::ElectrodeSettings::sigma)
      .def_readonly("decay", &brain::ElectrodeSettings::decay);

  py::class_<brain::ModularRnn>(m, "ModularRnn", "The modular RNN of Michaels et al. 2020 (M1, F5, AIP).")
      .def(py::init([](int obs_dim, int act_dim, int units_per_module, std::vector<int> head_hidden,
                       const std::string& input_module, uint64_t seed) {
             brain::ModularRnnSettings s;
             s.units_per_module = units_per_module;
             s.head_hidden = std::move(head_hidden);
             s.input_module = brain::ParseModule(input_module);
             s.seed = seed;
             return brain::ModularRnn(obs_dim, act_dim, s);
           }),
           py::arg("obs_dim"), py::arg("act_dim"), py::arg("units_per_module") = 100,
           py::arg("head_hidden") = std::vector<int>{256, 256}, py::arg("input_module") = "AIP",
           py::arg("seed") = 0)
      .def("train_sequences",
           [](brain::ModularRnn& self, const FloatArray& obs, const FloatArray& targets, int steps) {
             if (obs.ndim() != 2 || targets.ndim() != 2) throw py::value_error("obs and targets should be 2-D");
             Eigen::Map<const nn::Matrix> o(obs.data(), obs.shape(0), obs.shape(1));
             Eigen::Map<const nn::Matrix> t(targets.data(), targets.shape(0), targets.shape(1));
             py::gil_scoped_release release;
             return self.TrainSequences(o, t, steps);
           },
           py::arg("obs"), py::arg("targets"), py::arg("steps"),
           "obs (B, T*obs_dim), targets (B, T*act_dim) in [-1, 1]: one BPTT Adam step; returns the MSE")
      .def("set_learning_rate", &brain::ModularRnn::SetLearningRate, py::arg("lr"))
      .def("silence_fraction",
           [](brain::ModularRnn& self, const std::string& module, double p, uint64_t seed) {
             self.SilenceFraction(brain::ParseModule(module), p, seed);
           },
           py::arg("module"), py::arg("p"), py::arg("seed"))
      .def("silence_range",
           [](brain::ModularRnn& self, const std::string& module, int begin, int end) {
             self.SilenceRange(brain::ParseModule(module), begin, end);
           },
           py::arg("module"), py::arg("begin"), py::arg("end"))
      .def("cut_f5_m1", &brain::ModularRnn::CutF5M1)
      .def("lesion_block",
           [](brain::ModularRnn& self, const std::string& from, const std::string& to, double p, uint64_t seed) {
             self.LesionBlock(brain::ParseModule(from), brain::ParseModule(to), p, seed);
           },
           py::arg("source"), py::arg("target"), py::arg("p"), py::arg("seed"))
      .def_property_readonly("topology", [](const brain::ModularRnn& r) { return nn::Matrix(r.topology()); })
      .def_property_readonly("connection_mask", [](const brain::ModularRnn& r) { return nn::Matrix(r.connection_mask()); })
      .def_property_readonly("recurrent", [](const brain::ModularRnn& r) { return nn::Matrix(r.recurrent()); })
      .def_property_readonly("unit_mask", [](const brain::ModularRnn& r) { return Eigen::VectorXf(r.unit_mask()); })
      .def_property_readonly("obs_dim", &brain::ModularRnn::obs_dim)
      .def_property_readonly("act_dim", &brain::ModularRnn::act_dim)
      .def("save", &brain::ModularRnn::Save, py::arg("path"))
      .def_static("load", &brain::ModularRnn::Load, py::arg("path"));

  py::class_<CoprocessorMdp>(m, "CoprocessorMdp", "M-bar: a C++ task driven through a brain by stimulation.")
      .def_static("with_mlp_brain",
                  [](const std::string& task_id, const std::string& model_root, const nn::Mlp& actor, double lesion,
                     uint64_t injury_seed, int stim_dim, uint64_t stim_seed, safety::EnvelopeSettings envelope) {
                    auto task = sim::MakeTask(task_id, model_root);
                    auto b = MakeMlpBrain(task->spec(), actor, lesion, injury_seed, stim_dim, stim_seed);
                    return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), envelope);
                  },
                  py::arg("task_id"), py::arg("model_root"), py::arg("actor"), py::arg("lesion"),
                  py::arg("injury_seed"), py::arg("stim_dim"), py::arg("stim_seed"), py::arg("envelope"))
      .def_static("with_mrnn_brain",
                  [](const std::string& task_id, const std::string& model_root, const brain::ModularRnn& rnn,
                     brain::ElectrodeSettings electrodes, safety::EnvelopeSettings envelope) {
                    auto task = sim::MakeTask(task_id, model_root);
                    auto b = MakeMrnnBrain(task->spec(), rnn, electrodes);
                    return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), envelope);
                  },
                  py::arg("task_id"), py::arg("model_root"), py::arg("rnn"), py::arg("electrodes"),
                  py::arg("envelope"))
      .def("reset",
           [](CoprocessorMdp& self, uint64_t seed) {
             sim::Vec obs(self.task().spec().obs_dim);
             self.Reset(seed, obs);
             return obs;
           },
           py::arg("seed"))
      .def("step",
           [](CoprocessorMdp& self, const DoubleArray& stim) {
             sim::Vec obs(self.task().spec().obs_dim), action(self.task().spec().act_dim), applied(self.stim_dim());
             const CoprocessorStep s = self.Step(Vector1d(stim, "stimulation"), obs, action, applied);
             return StepTuple(s, obs, action, applied, self.envelope_events());
           },
           py::arg("stimulation"), "-> (obs, reward, terminated, truncated, info with world_action, envelope_events)")
      .def_property_readonly("task", [](CoprocessorMdp& self) -> sim::Task& { return self.task(); },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("stim_dim", &CoprocessorMdp::stim_dim)
      .def_property_readonly("envelope_events", &CoprocessorMdp::envelope_events)
      .def("brain_state", [](CoprocessorMdp& self) { return BrainState(self.brain().brain()); },
           "the brain's inspection arrays (lesion mask, stimulated units or electrodes, RNN state and rates)");

  py::class_<StimulatedBrain>(m, "StimulatedBrain", "A brain behind its envelope, for Python tasks (LunarLander).")
      .def_static("with_mlp_brain",
                  [](const nn::Mlp& actor, const DoubleArray& low, const DoubleArray& high, double lesion,
                     uint64_t injury_seed, int stim_dim, uint64_t stim_seed, safety::EnvelopeSettings envelope) {
                    auto l = Vector1d(low, "act_low"), h = Vector1d(high, "act_high");
                    auto b = std::make_unique<brain::MlpBrain>(
                        actor, std::vector<double>(l.data(), l.data() + l.size()),
                        std::vector<double>(h.data(), h.data() + h.size()),
                        brain::MlpBrainSettings{lesion, injury_seed, stim_dim, stim_seed});
                    return std::make_unique<StimulatedBrain>(std::move(b), envelope);
                  },
                  py::arg("actor"), py::arg("act_low"), py::arg("act_high"), py::arg("lesion"), py::arg("injury_seed"),
                  py::arg("stim_dim"), py::arg("stim_seed"), py::arg("envelope"))
      .def("reset", &StimulatedBrain::Reset, py::arg("seed"))
      .def("act",
           [](StimulatedBrain& self, const DoubleArray& obs, const DoubleArray& stim) {
             auto o = Vector1d(obs, "obs");
             auto c = Vector1d(stim, "stimulation");
             if (o.size() != self.brain().obs_dim()) throw py::value_error("obs.size should be " + std::to_string(self.brain().obs_dim()));
             if (c.size() != self.stim_dim()) throw py::value_error("stimulation.size should be " + std::to_string(self.stim_dim()));
             sim::Vec applied(self.stim_dim()), action(self.brain().act_dim());
             const safety::EnvelopeReport r = self.Act(o.data(), c.data(), applied.data(), action.data());
             return py::make_tuple(action, applied, r.changed);
           },
           py::arg("obs"), py::arg("stimulation"), "-> (world action, applied stimulation, envelope changed it)")
      .def_property_readonly("stim_dim", &StimulatedBrain::stim_dim)
      .def("brain_state", [](StimulatedBrain& self) { return BrainState(self.brain()); });

  py::class_<BrainModel>(m, "BrainModel", "f-hat: (obs, stim) -> world action in [-1, 1], fitted as SPEC 5 says.")
      .def(py::init([](int obs_dim, int stim_dim, const DoubleArray& low, const DoubleArray& high, uint64_t seed) {
             auto l = Vector1d(low, "act_low"), h = Vector1d(high, "act_high");
             return BrainModel(obs_dim, stim_dim, std::vector<double>(l.data(), l.data() + l.size()),
                               std::vector<double>(h.data(), h.data() + h.size()), BrainModelSettings{}, seed);
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("act_low"), py::arg("act_high"), py::arg("seed") = 0)
      .def("add",
           [](BrainModel& self, const DoubleArray& obs, const DoubleArray& stim, const DoubleArray& world_action) {
             auto o = Vector1d(obs, "obs"), c = Vector1d(stim, "stimulation"), a = Vector1d(world_action, "world_action");
             if (o.size() != self.obs_dim() || c.size() != self.stim_dim() || a.size() != self.act_dim()) {
               throw py::value_error("add expects obs (" + std::to_string(self.obs_dim()) + "), stimulation (" +
                                     std::to_string(self.stim_dim()) + ") and world_action (" +
                                     std::to_string(self.act_dim()) + ")");
             }
             self.Add(o.data(), c.data(), a.data());
           },
           py::arg("obs"), py::arg("stimulation"), py::arg("world_action"), "keeps one real transition")
      .def("fit",
           [](BrainModel& self) {
             FitReport r;
             {
               py::gil_scoped_release release;
               r = self.Fit();
             }
             return py::make_tuple(r.epochs, r.loss);
           },
           "-> (epochs, last epoch's mean loss)")
      .def("__len__", &BrainModel::size)
      .def_property_readonly("net", [](const BrainModel& self) { return self.net(); }, "a copy of the MLP");

  py::class_<ModelMdp>(m, "ModelMdp", "M-hat: a task driven through a brain model f-hat.")
      .def(py::init([](const std::string& task_id, const std::string& model_root, const nn::Mlp& brain_model,
                       safety::EnvelopeSettings envelope) {
             return std::make_unique<ModelMdp>(sim::MakeTask(task_id, model_root), brain_model, envelope);
           }),
           py::arg("task_id"), py::arg("model_root"), py::arg("brain_model"), py::arg("envelope"))
      .def_static("for_python_task",
                  [](py::object task, const nn::Mlp& brain_model, safety::EnvelopeSettings envelope) {
                    return std::make_unique<ModelMdp>(std::make_unique<PythonTask>(std::move(task)), brain_model,
                                                      envelope);
                  },
                  py::arg("task"), py::arg("brain_model"), py::arg("envelope"),
                  "M-hat on a task object that lives in Python (LunarLander's GymnasiumTask), stepped from C++")
      .def("reset",
           [](ModelMdp& self, uint64_t seed) {
             sim::Vec obs(self.task().spec().obs_dim);
             self.Reset(seed, obs);
             return obs;
           },
           py::arg("seed"))
      .def("step",
           [](ModelMdp& self, const DoubleArray& stim) {
             sim::Vec obs(self.task().spec().obs_dim), action(self.task().spec().act_dim), applied(self.stim_dim());
             const CoprocessorStep s = self.Step(Vector1d(stim, "stimulation"), obs, action, applied);
             return StepTuple(s, obs, action, applied, 0);
           },
           py::arg("stimulation"))
      .def_property_readonly("task", [](ModelMdp& self) -> sim::Task& { return self.task(); },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("stim_dim", &ModelMdp::stim_dim);
}

}  // namespace copac::bindings
