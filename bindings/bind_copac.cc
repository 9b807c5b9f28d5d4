// Python face of cpp/brain, cpp/safety and cpp/copac: brains are built inside the coprocessor
// MDPs (or a StimulatedBrain), so stimulation can reach them only through the envelope.
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "brain/brain_registry.h"
#include "brain/mrnn_brain.h"
#include "copac/brain_model.h"
#include "copac/coprocessor.h"
#include "copac/mbar_setup.h"
#include "python_task.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

// an M-bar over a modular RNN built by hand (train_mrnn's network in training, tests); the
// packaged brains are composed by copac::MakeCoprocessorMdp (copac/mbar_setup.h)
std::unique_ptr<brain::Brain> HandBuiltMrnnBrain(const sim::TaskSpec& spec, const brain::ModularRnn& rnn,
                                                 brain::ElectrodeLayout electrodes) {
  return std::make_unique<brain::MrnnBrain>(rnn, spec.act_low, spec.act_high, std::move(electrodes));
}

// --- the brain's state and one-step look-ahead, shared by CoprocessorMdp and StimulatedBrain ---

sim::Vec GetBrainState(const StimulatedBrain& sb) {
  sim::Vec state(sb.brain().state_size());
  sb.brain().SaveState(state.data());
  return state;
}

std::string StateLayout(const brain::Brain& b) {
  const std::string layout = b.Describe().state_layout;
  if (!layout.empty()) return " (" + layout + ")";
  return b.state_size() == 0 ? " (the brain is stateless)" : "";
}

// a 1-D float64 array of brain state, its size checked; the brain checks the values
Eigen::Map<const Eigen::VectorXd> BrainStateArg(const StimulatedBrain& sb, const DoubleArray& state) {
  auto v = Vector1d(state, "brain state");
  if (v.size() != sb.brain().state_size()) {
    throw py::value_error("brain state should have " + std::to_string(sb.brain().state_size()) + " entries" +
                          StateLayout(sb.brain()) + ", got " + std::to_string(v.size()));
  }
  return v;
}

void SetBrainState(StimulatedBrain& sb, const DoubleArray& state) {
  sb.brain().RestoreState(BrainStateArg(sb, state).data());  // std::invalid_argument -> ValueError
}

sim::Vec BrainActFrom(StimulatedBrain& sb, const DoubleArray& state, const DoubleArray& obs, const DoubleArray& stim) {
  auto s = BrainStateArg(sb, state);
  sb.brain().CheckState(s.data());
  auto o = Vector1d(obs, "obs");
  auto c = Vector1d(stim, "stimulation");
  if (o.size() != sb.brain().obs_dim()) {
    throw py::value_error("obs.size should be " + std::to_string(sb.brain().obs_dim()) + ", got " +
                          std::to_string(o.size()));
  }
  if (!o.allFinite()) throw py::value_error("obs should be finite");
  if (c.size() != sb.stim_dim()) {
    throw py::value_error("stimulation.size should be " + std::to_string(sb.stim_dim()) + ", got " +
                          std::to_string(c.size()));
  }
  sim::Vec applied(sb.stim_dim()), action(sb.brain().act_dim());
  sb.ActFrom(s.data(), o.data(), c.data(), applied.data(), action.data());
  return action;
}

sim::Vec GetEnvelopeState(const StimulatedBrain& sb) {
  sim::Vec state(sb.envelope().state_size());
  sb.envelope().SaveState(state.data());
  return state;
}

void SetEnvelopeState(StimulatedBrain& sb, const DoubleArray& state) {
  auto v = Vector1d(state, "envelope state");
  if (v.size() != sb.envelope().state_size()) {
    throw py::value_error("envelope state should have " + std::to_string(sb.envelope().state_size()) +
                          " entries (previous stimulation: " + std::to_string(sb.stim_dim()) +
                          ", charge used: 1), got " + std::to_string(v.size()));
  }
  sb.envelope().RestoreState(v.data());
}

sim::Vec RecordedActivity(const StimulatedBrain& sb) {
  const brain::Brain& b = sb.brain();
  if (b.recorded_size() == 0) throw py::value_error("recorded activity needs a modular RNN brain (electrodes on M1)");
  sim::Vec out(b.recorded_size());
  b.RecordedActivity(out.data());
  return out;
}

constexpr const char* kGetBrainStateDoc =
    "the brain's state as float64 (state_size entries): for a modular RNN [x (300), r (300), the "
    "electrodes' carried-over current (100)]; empty for a stateless MLP brain. The safety "
    "envelope's state is separate (get_envelope_state).";
constexpr const char* kSetBrainStateDoc =
    "makes `state` (from get_brain_state) the brain's state; ValueError for a wrong size, a non-finite "
    "entry, a rate outside [0, 1] or activity on a silenced unit (the brain is then unchanged)";
constexpr const char* kActFromDoc =
    "-> the world action f(obs, stimulation) from brain `state`, without changing the brain or the "
    "envelope; the stimulation passes the envelope as it stands now (its preview, not advanced)";
constexpr const char* kEnvelopeStateDoc = "[previous stimulation (stim_dim), charge used this episode]";
constexpr const char* kRecordedDoc =
    "what each electrode records: the electrode-weighted M1 rates sum_i W[i, k] r[i] (stim_dim values); "
    "modular RNN brains only";

template <typename Class, typename Get>
void BindBrainStateApi(Class& cls, Get get) {
  cls.def_property_readonly("brain_state_size",
                            [get](typename Class::type& self) { return get(self).brain().state_size(); })
      .def(
          "get_brain_state", [get](typename Class::type& self) { return GetBrainState(get(self)); }, kGetBrainStateDoc)
      .def(
          "set_brain_state",
          [get](typename Class::type& self, const DoubleArray& state) { SetBrainState(get(self), state); },
          py::arg("state"), kSetBrainStateDoc)
      .def(
          "brain_act_from",
          [get](typename Class::type& self, const DoubleArray& state, const DoubleArray& obs, const DoubleArray& stim) {
            return BrainActFrom(get(self), state, obs, stim);
          },
          py::arg("state"), py::arg("obs"), py::arg("stimulation"), kActFromDoc)
      .def(
          "get_envelope_state", [get](typename Class::type& self) { return GetEnvelopeState(get(self)); },
          kEnvelopeStateDoc)
      .def(
          "set_envelope_state",
          [get](typename Class::type& self, const DoubleArray& state) { SetEnvelopeState(get(self), state); },
          py::arg("state"), kEnvelopeStateDoc)
      .def(
          "recorded_activity", [get](typename Class::type& self) { return RecordedActivity(get(self)); }, kRecordedDoc);
}

template <typename Mdp>
py::bytes MdpStateBytes(const Mdp& mdp) {
  nn::BinaryWriter out;
  mdp.SaveState(out);
  return py::bytes(out.bytes());
}

template <typename Mdp>
void LoadMdpState(Mdp& mdp, const py::bytes& state) {
  nn::BinaryReader in(std::string(state), "coprocessor MDP state");
  mdp.LoadState(in);
}

constexpr const char* kSaveMdpStateDoc =
    "-> bytes: everything that changes while the MDP runs (the task's state, the last observation, the "
    "brain's and the envelope's state, the envelope events); load_state on an MDP built the same way "
    "continues bit for bit (copac_cpp.coprocessor pickles its envs this way)";

py::tuple StepTuple(const CoprocessorStep& s, const sim::Task& task, sim::Vec obs, sim::Vec action, sim::Vec applied,
                    long events) {
  py::dict info;
  AddTaskInfo(task, info);
  info["world_action"] = action;
  info["applied_stimulation"] = applied;
  info["envelope_changed"] = s.envelope.changed;
  info["envelope_events"] = events;
  if (s.result.unstable) info["unstable"] = true;
  if (s.model_nonfinite) info["model_nonfinite"] = true;
  return py::make_tuple(obs, s.result.reward, s.result.terminated, s.result.truncated, info);
}

// What M-bar (CoprocessorMdp) and M-hat (ModelMdp) show Python alike: reset, step, the task, the
// stimulation size and the state bytes; events(self) is the envelope events a step's info reports.
template <typename Mdp, typename Events>
void BindMdpApi(py::class_<Mdp>& cls, Events events) {
  cls.def(
         "reset",
         [](Mdp& self, uint64_t seed) {
           sim::Vec obs(self.task().spec().obs_dim);
           self.Reset(seed, obs);
           return obs;
         },
         py::arg("seed"))
      .def(
          "step",
          [events](Mdp& self, const DoubleArray& stim) {
            sim::Vec obs(self.task().spec().obs_dim), action(self.task().spec().act_dim), applied(self.stim_dim());
            const CoprocessorStep s = self.Step(Vector1d(stim, "stimulation"), obs, action, applied);
            return StepTuple(s, self.task(), obs, action, applied, events(self));
          },
          py::arg("stimulation"), "-> (obs, reward, terminated, truncated, info with world_action, envelope_events)")
      .def_property_readonly(
          "task", [](Mdp& self) -> sim::Task& { return self.task(); }, py::return_value_policy::reference_internal)
      .def_property_readonly("stim_dim", &Mdp::stim_dim)
      .def("save_state", &MdpStateBytes<Mdp>, kSaveMdpStateDoc)
      .def("load_state", &LoadMdpState<Mdp>, py::arg("state"));
}

// inspection of whichever brain sits behind the envelope
py::dict BrainState(const brain::Brain& b) {
  py::dict d;
  d["stim_dim"] = b.stim_dim();
  const brain::BrainDescription description = b.Describe();
  if (!description.kind.empty()) d["kind"] = description.kind;
  for (const auto& [name, value] : description.parts) {
    std::visit([&d, &name = name](const auto& v) { d[name.c_str()] = v; }, value);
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
      .def_readonly("charge_budget", &safety::EnvelopeSettings::charge_budget)
      .def(py::pickle(
          [](const safety::EnvelopeSettings& s) { return py::make_tuple(s.amplitude, s.max_slew, s.charge_budget); },
          [](const py::tuple& t) {
            safety::EnvelopeSettings s{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
            s.Validate();
            return s;
          }))
      .def("__repr__", [](const safety::EnvelopeSettings& s) {
        return "EnvelopeSettings(amplitude=" + py::repr(py::float_(s.amplitude)).cast<std::string>() +
               ", max_slew=" + py::repr(py::float_(s.max_slew)).cast<std::string>() +
               ", charge_budget=" + py::repr(py::float_(s.charge_budget)).cast<std::string>() + ")";
      });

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
      .def_readonly("decay", &brain::ElectrodeSettings::decay)
      .def(py::pickle([](const brain::ElectrodeSettings& s) { return py::make_tuple(s.count, s.sigma, s.decay); },
                      [](const py::tuple& t) {
                        brain::ElectrodeSettings s{t[0].cast<int>(), t[1].cast<double>(), t[2].cast<double>()};
                        s.Validate();
                        return s;
                      }));

  py::class_<brain::ElectrodeLayout>(
      m, "ElectrodeLayout",
      "K electrodes on the M1 line as data: weights (units x K, each column summing to 1) and the "
      "temporal kernel buffer += gain * W c; s = buffer; buffer *= (1 - decay).")
      .def(py::init([](const FloatArray& weights, double gain, double decay) {
             if (weights.ndim() != 2) throw py::value_error("electrode weights should be a 2-D (units, K) array");
             nn::Matrix w = Eigen::Map<const nn::Matrix>(weights.data(), weights.shape(0), weights.shape(1));
             return brain::WeightLayout(std::move(w), gain, decay);
           }),
           py::arg("weights"), py::arg("gain") = 1.0, py::arg("decay") = 1.0,
           "weights (units, K), non-negative; each column is scaled to sum 1")
      .def_static("gaussian", &brain::GaussianLayout, py::arg("n_units"), py::arg("centres"), py::arg("sigma"),
                  py::arg("gain") = 1.0, py::arg("decay") = 1.0,
                  "Gaussian electrodes at `centres` (unit coordinates) of width sigma, normalised")
      .def_static("from_units", &brain::UnitListLayout, py::arg("n_units"), py::arg("units"), py::arg("gain") = 1.0,
                  py::arg("decay") = 1.0, "electrode k drives the units units[k] with equal weight")
      .def_static("even", &brain::EvenLayout, py::arg("n_units"), py::arg("settings"),
                  "the evenly spaced layout of ElectrodeSettings (centres k n / (K + 1))")
      .def_static(
          "preset",
          [](const std::string& name, int stim_dim, int n_units) {
            return brain::EvenLayout(n_units, brain::ElectrodePreset(name, stim_dim));
          },
          py::arg("name"), py::arg("stim_dim"), py::arg("n_units") = 100, "'icml' or 'bryan' (docs/spec.md §3.2)")
      .def_property_readonly("weights", [](const brain::ElectrodeLayout& l) { return nn::Matrix(l.weights); })
      .def_readonly("gain", &brain::ElectrodeLayout::gain)
      .def_readonly("decay", &brain::ElectrodeLayout::decay)
      .def_property_readonly("count", &brain::ElectrodeLayout::count)
      .def_property_readonly("units", &brain::ElectrodeLayout::units)
      // the weights as they are (already normalised: not scaled again, so the copy is bit for bit)
      .def(py::pickle(
          [](const brain::ElectrodeLayout& l) { return py::make_tuple(nn::Matrix(l.weights), l.gain, l.decay); },
          [](const py::tuple& t) {
            brain::ElectrodeLayout l;
            l.weights = t[0].cast<nn::Matrix>();
            l.gain = t[1].cast<double>();
            l.decay = t[2].cast<double>();
            l.Validate();
            return l;
          }))
      .def("__repr__", [](const brain::ElectrodeLayout& l) {
        return "ElectrodeLayout(" + std::to_string(l.count()) + " electrodes on " + std::to_string(l.units()) +
               " units, gain " + std::to_string(l.gain) + ", decay " + std::to_string(l.decay) + ")";
      });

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
           py::arg("head_hidden") = std::vector<int>{256, 256}, py::arg("input_module") = "AIP", py::arg("seed") = 0)
      .def(
          "train_sequences",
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
      .def(
          "silence_fraction",
          [](brain::ModularRnn& self, const std::string& module, double p, uint64_t seed) {
            self.SilenceFraction(brain::ParseModule(module), p, seed);
          },
          py::arg("module"), py::arg("p"), py::arg("seed"))
      .def(
          "silence_range",
          [](brain::ModularRnn& self, const std::string& module, int begin, int end) {
            self.SilenceRange(brain::ParseModule(module), begin, end);
          },
          py::arg("module"), py::arg("begin"), py::arg("end"))
      .def("cut_f5_m1", &brain::ModularRnn::CutF5M1)
      .def(
          "lesion_block",
          [](brain::ModularRnn& self, const std::string& from, const std::string& to, double p, uint64_t seed) {
            self.LesionBlock(brain::ParseModule(from), brain::ParseModule(to), p, seed);
          },
          py::arg("source"), py::arg("target"), py::arg("p"), py::arg("seed"))
      .def_property_readonly("topology", [](const brain::ModularRnn& r) { return nn::Matrix(r.topology()); })
      .def_property_readonly("connection_mask",
                             [](const brain::ModularRnn& r) { return nn::Matrix(r.connection_mask()); })
      .def_property_readonly("recurrent", [](const brain::ModularRnn& r) { return nn::Matrix(r.recurrent()); })
      .def_property_readonly("unit_mask", [](const brain::ModularRnn& r) { return Eigen::VectorXf(r.unit_mask()); })
      .def_property_readonly("obs_dim", &brain::ModularRnn::obs_dim)
      .def_property_readonly("act_dim", &brain::ModularRnn::act_dim)
      .def("save", &brain::ModularRnn::Save, py::arg("path"))
      .def(SerializedPickle<brain::ModularRnn>("ModularRnn"))
      .def_static("load", &brain::ModularRnn::Load, py::arg("path"));

  // dynamic_attr: Python keeps what it knows about the M-bar on it (the electrode placement)
  py::class_<CoprocessorMdp> mdp(m, "CoprocessorMdp", py::dynamic_attr(),
                                 "M-bar: a C++ task driven through a brain by stimulation.");
  mdp.def_static(
         "with_mrnn_brain",
         [](const std::string& task_id, const std::string& model_root, const brain::ModularRnn& rnn,
            brain::ElectrodeLayout electrodes, safety::EnvelopeSettings envelope) {
           auto task = sim::MakeTask(task_id, model_root);
           auto b = HandBuiltMrnnBrain(task->spec(), rnn, std::move(electrodes));
           return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), envelope);
         },
         py::arg("task_id"), py::arg("model_root"), py::arg("rnn"), py::arg("electrodes"), py::arg("envelope"))
      .def_static(
          "with_mrnn_brain",
          [](const std::string& task_id, const std::string& model_root, const brain::ModularRnn& rnn,
             brain::ElectrodeSettings electrodes, safety::EnvelopeSettings envelope) {
            auto task = sim::MakeTask(task_id, model_root);
            auto b = HandBuiltMrnnBrain(task->spec(), rnn, brain::EvenLayout(rnn.units_per_module(), electrodes));
            return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), envelope);
          },
          py::arg("task_id"), py::arg("model_root"), py::arg("rnn"), py::arg("electrodes"), py::arg("envelope"))
      .def_property_readonly("envelope_events", &CoprocessorMdp::envelope_events)
      .def(
          "brain_state", [](CoprocessorMdp& self) { return BrainState(self.brain().brain()); },
          "the brain's inspection arrays (lesion mask, stimulated units or electrodes, RNN state and rates)");
  BindMdpApi(mdp, [](const CoprocessorMdp& self) { return self.envelope_events(); });
  BindBrainStateApi(mdp, [](CoprocessorMdp& self) -> StimulatedBrain& { return self.brain(); });

  py::class_<StimulatedBrain> stimulated(m, "StimulatedBrain",
                                         "A brain behind its envelope, for Python tasks (LunarLander).");
  stimulated
      .def_static(
          "with_mrnn_brain",
          [](const brain::ModularRnn& rnn, const DoubleArray& low, const DoubleArray& high,
             brain::ElectrodeLayout electrodes, safety::EnvelopeSettings envelope) {
            auto l = Vector1d(low, "act_low"), h = Vector1d(high, "act_high");
            auto b = std::make_unique<brain::MrnnBrain>(rnn, std::vector<double>(l.data(), l.data() + l.size()),
                                                        std::vector<double>(h.data(), h.data() + h.size()),
                                                        std::move(electrodes));
            return std::make_unique<StimulatedBrain>(std::move(b), envelope);
          },
          py::arg("rnn"), py::arg("act_low"), py::arg("act_high"), py::arg("electrodes"), py::arg("envelope"),
          "a modular RNN brain without a task (for oracles and tests): act(obs, stimulation) steps it")
      .def("reset", &StimulatedBrain::Reset, py::arg("seed"))
      .def(
          "act",
          [](StimulatedBrain& self, const DoubleArray& obs, const DoubleArray& stim) {
            auto o = Vector1d(obs, "obs");
            auto c = Vector1d(stim, "stimulation");
            if (o.size() != self.brain().obs_dim())
              throw py::value_error("obs.size should be " + std::to_string(self.brain().obs_dim()));
            if (c.size() != self.stim_dim())
              throw py::value_error("stimulation.size should be " + std::to_string(self.stim_dim()));
            sim::Vec applied(self.stim_dim()), action(self.brain().act_dim());
            const safety::EnvelopeReport r = self.Act(o.data(), c.data(), applied.data(), action.data());
            return py::make_tuple(action, applied, r.changed);
          },
          py::arg("obs"), py::arg("stimulation"), "-> (world action, applied stimulation, envelope changed it)")
      .def_property_readonly("stim_dim", &StimulatedBrain::stim_dim)
      .def("brain_state", [](StimulatedBrain& self) { return BrainState(self.brain()); });
  BindBrainStateApi(stimulated, [](StimulatedBrain& self) -> StimulatedBrain& { return self; });

  // --- the one composition of an M-bar (cpp/copac/mbar_setup.h) ---
  py::class_<MbarSetup>(m, "MbarSetup",
                        "How an M-bar is composed: the task, the registered brain with its injury, stimulation "
                        "channels and electrodes, and the envelope (validated when made).")
      .def(py::init([](const std::string& task_id, const std::string& model_root,
                       std::vector<std::string> network_roots, const std::string& brain, double lesion,
                       uint64_t injury_seed, int stim_dim, uint64_t stim_seed, const std::string& electrode_preset,
                       std::optional<brain::ElectrodeLayout> electrode_layout, safety::EnvelopeSettings envelope) {
             MbarSetup s;
             s.model_root = model_root;
             s.brain = brain;
             s.brain_spec = brain::BrainSpec{
                 task_id,          std::move(network_roots),   lesion, injury_seed, stim_dim, stim_seed,
                 electrode_preset, std::move(electrode_layout)};
             s.envelope = envelope;
             s.Validate();
             return s;
           }),
           py::kw_only(), py::arg("task_id"), py::arg("model_root"), py::arg("network_roots"), py::arg("brain") = "mlp",
           py::arg("lesion") = 0.0, py::arg("injury_seed") = 0, py::arg("stim_dim") = 2, py::arg("stim_seed") = 0,
           py::arg("electrode_preset") = "icml", py::arg("electrode_layout") = py::none(),
           py::arg("envelope") = safety::EnvelopeSettings{})
      .def_property_readonly("task_id", [](const MbarSetup& s) { return s.brain_spec.task_id; })
      .def_readonly("model_root", &MbarSetup::model_root)
      .def_property_readonly("network_roots", [](const MbarSetup& s) { return s.brain_spec.network_roots; })
      .def_readonly("brain", &MbarSetup::brain)
      .def_property_readonly("lesion", [](const MbarSetup& s) { return s.brain_spec.lesion; })
      .def_property_readonly("injury_seed", [](const MbarSetup& s) { return s.brain_spec.injury_seed; })
      .def_property_readonly("stim_dim", [](const MbarSetup& s) { return s.brain_spec.stim_dim; })
      .def_property_readonly("stim_seed", [](const MbarSetup& s) { return s.brain_spec.stim_seed; })
      .def_property_readonly("electrode_preset", [](const MbarSetup& s) { return s.brain_spec.electrode_preset; })
      .def_property_readonly("electrode_layout", [](const MbarSetup& s) { return s.brain_spec.electrode_layout; })
      .def_readonly("envelope", &MbarSetup::envelope);

  m.def("make_coprocessor_mdp", &MakeCoprocessorMdp, py::arg("setup"),
        "M-bar for a C++ task: the task, the registered brain injured as the setup says, the envelope");
  m.def(
      "make_stimulated_brain",
      [](const MbarSetup& setup, py::object task) {
        const sim::TaskSpec spec = PythonTask(std::move(task)).spec();  // reads the task's action box
        return MakeStimulatedBrain(setup, spec);
      },
      py::arg("setup"), py::arg("task"),
      "the setup's brain behind its envelope, for a task stepped from Python (LunarLander)");
  m.def(
      "injured_modular_rnn", [](const MbarSetup& setup) { return brain::InjuredModularRnn(setup.brain_spec); },
      py::arg("setup"), "the modular RNN the setup's injury leaves (its unit mask places electrodes after the injury)");
  m.def("brain_names", &brain::BrainNames, "the registered brains (brain/brain_registry.h)");

  py::class_<BrainModel>(m, "BrainModel",
                         "f-hat: (obs, stim) -> world action in [-1, 1], fitted as docs/spec.md §5 says.")
      .def(py::init([](int obs_dim, int stim_dim, const DoubleArray& low, const DoubleArray& high, uint64_t seed,
                       const std::string& fitter, bool previous_action, bool recorded) {
             auto l = Vector1d(low, "act_low"), h = Vector1d(high, "act_high");
             BrainModelSettings settings;
             settings.fitter = ParseBrainModelFitter(fitter);
             settings.previous_action = previous_action;
             settings.recorded = recorded;
             return BrainModel(obs_dim, stim_dim, std::vector<double>(l.data(), l.data() + l.size()),
                               std::vector<double>(h.data(), h.data() + h.size()), settings, seed);
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("act_low"), py::arg("act_high"), py::arg("seed") = 0,
           py::arg("fitter") = "adam", py::arg("previous_action") = false, py::arg("recorded") = false,
           "fitter: 'adam' (docs/spec.md §5) or 'lm' (Levenberg-Marquardt, Ceres); previous_action, recorded: f-hat "
           "also reads the previous world action in [-1, 1] units and the electrodes' recording (stim_dim), so "
           "its obs argument is the observation followed by them (docs/spec.md §11.8)")
      .def_property_readonly("state_dim", &BrainModel::state_dim,
                             "f-hat's state input: obs_dim (+ act_dim) (+ stim_dim)")
      .def_property_readonly("fitter",
                             [](const BrainModel& self) { return BrainModelFitterName(self.settings().fitter); })
      .def_property_readonly(
          "last_lm_report",
          [](const BrainModel& self) {
            const LmFitReport& r = self.last_lm_report();
            return py::dict(py::arg("iterations") = r.iterations, py::arg("start_holdout_loss") = r.start_holdout_loss,
                            py::arg("holdout_loss") = r.holdout_loss, py::arg("train_loss") = r.train_loss,
                            py::arg("converged") = r.converged, py::arg("termination") = r.termination);
          },
          "the lm fitter's account of the last fit (after an lm fit only)")
      .def(
          "add",
          [](BrainModel& self, const DoubleArray& obs, const DoubleArray& stim, const DoubleArray& world_action) {
            auto o = Vector1d(obs, "obs"), c = Vector1d(stim, "stimulation"),
                 a = Vector1d(world_action, "world_action");
            if (o.size() != self.state_dim() || c.size() != self.stim_dim() || a.size() != self.act_dim()) {
              throw py::value_error("add expects obs (" + std::to_string(self.state_dim()) + "), stimulation (" +
                                    std::to_string(self.stim_dim()) + ") and world_action (" +
                                    std::to_string(self.act_dim()) + ")");
            }
            self.Add(o.data(), c.data(), a.data());
          },
          py::arg("obs"), py::arg("stimulation"), py::arg("world_action"), "keeps one real transition")
      .def(
          "fit",
          [](BrainModel& self) {
            const FitReport r = WithoutGil([&] { return self.Fit(); });
            return py::make_tuple(r.epochs, r.loss);
          },
          "-> (epochs, last epoch's mean loss)")
      .def("__len__", &BrainModel::size)
      .def_property_readonly(
          "net", [](const BrainModel& self) { return self.net(); }, "a copy of the MLP");

  py::class_<ModelMdp> model_mdp(m, "ModelMdp", "M-hat: a task driven through a brain model f-hat.");
  model_mdp
      .def(py::init([](const std::string& task_id, const std::string& model_root, const nn::Mlp& brain_model,
                       safety::EnvelopeSettings envelope) {
             return std::make_unique<ModelMdp>(sim::MakeTask(task_id, model_root), brain_model, envelope);
           }),
           py::arg("task_id"), py::arg("model_root"), py::arg("brain_model"), py::arg("envelope"))
      .def_static(
          "for_python_task",
          [](py::object task, const nn::Mlp& brain_model, safety::EnvelopeSettings envelope) {
            return std::make_unique<ModelMdp>(std::make_unique<PythonTask>(std::move(task)), brain_model, envelope);
          },
          py::arg("task"), py::arg("brain_model"), py::arg("envelope"),
          "M-hat on a task object that lives in Python (LunarLander's GymnasiumTask), stepped from C++");
  // M-hat keeps no envelope event count: its info reports 0
  BindMdpApi(model_mdp, [](const ModelMdp&) { return 0L; });
}

}  // namespace copac::bindings
