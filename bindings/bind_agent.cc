// Python face of CopAC's online phase: the stimulation searches, the agent and its ablations,
// the inverse-model baseline, and the online protocol's episodes (run with the GIL released).
#include <algorithm>
#include <optional>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "copac/cem_search.h"
#include "copac/copac_agent.h"
#include "copac/gradient_search.h"
#include "copac/grid_search.h"
#include "copac/inverse_model_policy.h"
#include "copac/lbfgs_search.h"
#include "copac/online_protocol.h"
#include "copac/policy_checkpoint.h"
#include "copac/sac_stimulation_policy.h"
#include "python_task.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

// A read-write property `name` for a field of one of the settings' parts (outer.*part.*field),
// so that Python sees the nested settings as flat attributes.
template <typename Outer, typename Part, typename T, typename... Doc>
void DefPartField(py::class_<Outer>& cls, const char* name, Part Outer::*part, T Part::*field, const Doc&... doc) {
  cls.def_property(
      name, [part, field](const Outer& s) { return s.*part.*field; },
      [part, field](Outer& s, T v) { s.*part.*field = v; }, doc...);
}

void CheckSize(const Eigen::Ref<const sim::Vec>& v, int size, const char* what) {
  if (v.size() != size) {
    throw py::value_error(std::string(what) + ".size should be " + std::to_string(size) + ", got " +
                          std::to_string(v.size()));
  }
}

// The dimensions and action box of a task that lives in Python.
sim::TaskSpec PythonTaskSpec(int obs_dim, const DoubleArray& act_low, const DoubleArray& act_high) {
  auto low = Vector1d(act_low, "act_low"), high = Vector1d(act_high, "act_high");
  if (obs_dim < 1 || low.size() < 1 || low.size() != high.size() || !((high - low).array() > 0).all()) {
    throw py::value_error("a task needs obs_dim >= 1 and an action box with act_low < act_high");
  }
  sim::TaskSpec spec;
  spec.id = "python task";
  spec.obs_dim = obs_dim;
  spec.act_dim = static_cast<int>(low.size());
  spec.act_low.assign(low.data(), low.data() + low.size());
  spec.act_high.assign(high.data(), high.data() + high.size());
  return spec;
}

// The Python task M-hat steps should be the task the agent acts on.
void CheckSameTask(const sim::TaskSpec& given, const sim::TaskSpec& model) {
  auto describe = [](const sim::TaskSpec& spec) {
    std::string text = "obs_dim " + std::to_string(spec.obs_dim) + ", action box";
    for (int j = 0; j < spec.act_dim; ++j) {
      text += " [" + std::to_string(spec.act_low[j]) + ", " + std::to_string(spec.act_high[j]) + "]";
    }
    return text;
  };
  if (given.obs_dim != model.obs_dim || given.act_low != model.act_low || given.act_high != model.act_high) {
    throw py::value_error("model_task " + model.id + " (" + describe(model) + ") is not the agent's task (" +
                          describe(given) + ")");
  }
}

}  // namespace

void BindAgent(py::module_& m) {
  py::class_<StimSearch>(m, "StimSearch", "argmax over c in the box of min(Q1, Q2)(s, f_hat(s, c)).")
      .def(
          "argmax",
          [](StimSearch& self, const DoubleArray& obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2) {
            auto o = Vector1d(obs, "obs");
            // an f-hat that reads a context after the observation (the previous action) takes it here
            const int state_dim = std::max(self.obs_dim(), f_hat.input_size() - self.stim_dim());
            CheckSize(o, state_dim, "obs");
            sim::Vec stim(self.stim_dim());
            const double value = self.Argmax(o.data(), f_hat, q1, q2, stim.data());
            return py::make_tuple(stim, value);
          },
          py::arg("obs"), py::arg("f_hat"), py::arg("q1"), py::arg("q2"), "-> (best stimulation, its value)")
      .def_property_readonly("obs_dim", &StimSearch::obs_dim)
      .def_property_readonly("stim_dim", &StimSearch::stim_dim);
  py::class_<GridSearch, StimSearch>(m, "GridSearch", "every point of a regular grid (the reference's search)")
      .def(py::init<int, int, int, double>(), py::arg("obs_dim"), py::arg("stim_dim"), py::arg("points_per_dim") = 100,
           py::arg("amplitude") = 5.0)
      .def_property_readonly("size", &GridSearch::size);
  py::class_<GradientSearch, StimSearch>(m, "GradientSearch", "screened multi-start projected gradient ascent")
      .def(py::init([](int obs_dim, int stim_dim, double amplitude, int screen, int starts, int iterations, double step,
                       uint64_t seed) {
             return std::make_unique<GradientSearch>(obs_dim, stim_dim, amplitude,
                                                     GradientSearchSettings{screen, starts, iterations, step, seed});
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("amplitude") = 5.0, py::arg("screen") = 128,
           py::arg("starts") = 2, py::arg("iterations") = 10, py::arg("step") = 0.1, py::arg("seed") = 0);
  py::class_<CemSearch, StimSearch>(m, "CemSearch", "the cross-entropy method")
      .def(py::init([](int obs_dim, int stim_dim, double amplitude, int population, int elites, int iterations,
                       uint64_t seed) {
             return std::make_unique<CemSearch>(obs_dim, stim_dim, amplitude,
                                                CemSearchSettings{population, elites, iterations, 0.01, seed});
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("amplitude") = 5.0, py::arg("population") = 64,
           py::arg("elites") = 6, py::arg("iterations") = 6, py::arg("seed") = 0);

  py::class_<LbfgsSearch, StimSearch>(m, "LbfgsSearch",
                                      "L-BFGS (Ceres) from the gradient search's screening points; allocates")
      .def(py::init([](int obs_dim, int stim_dim, double amplitude, int screen, int starts, int max_iterations,
                       uint64_t seed) {
             LbfgsSearchSettings s;
             s.screen = screen;
             s.starts = starts;
             s.max_iterations = max_iterations;
             s.seed = seed;
             return std::make_unique<LbfgsSearch>(obs_dim, stim_dim, amplitude, s);
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("amplitude") = 5.0, py::arg("screen") = 128,
           py::arg("starts") = 2, py::arg("max_iterations") = 50, py::arg("seed") = 0)
      .def_property_readonly("not_converged", &LbfgsSearch::not_converged);

  py::class_<CopacSettings> copac_settings(
      m, "CopacSettings",
      "CopAC's settings (docs/spec.md §5-7 defaults); method = copac, copac-no-qupdate or copac-random.");
  copac_settings
      .def(py::init([](const std::string& method, const std::string& search) {
             CopacSettings s = CopacSettings::ForMethod(method);
             s.search = search;
             s.Validate();
             return s;
           }),
           py::arg("method") = "copac", py::arg("search") = "gradient")
      .def_property(
          "search", [](const CopacSettings& s) { return s.search; },
          [](CopacSettings& s, const std::string& name) {
            CopacSettings changed = s;
            changed.search = name;
            changed.Validate();
            s.search = name;
          })
      .def_property(
          "fitter", [](const CopacSettings& s) { return BrainModelFitterName(s.model.fitter); },
          [](CopacSettings& s, const std::string& name) { s.model.fitter = ParseBrainModelFitter(name); })
      .def_readwrite("grid_points", &CopacSettings::grid_points)
      .def_readwrite("target_grid_points", &CopacSettings::target_grid_points)
      .def_readwrite("q_update", &CopacSettings::q_update)
      .def_readwrite("random_collection", &CopacSettings::random_collection)
      .def_readwrite("collection_noise", &CopacSettings::collection_noise,
                     "std of the Gaussian noise on the argmax while collecting, a fraction of the amplitude");
  DefPartField(copac_settings, "model_fit_period", &CopacSettings::model, &BrainModelSettings::fit_period);
  DefPartField(copac_settings, "model_previous_action", &CopacSettings::model, &BrainModelSettings::previous_action,
               "f-hat also reads the previous world action (docs/spec.md §11.8)");
  DefPartField(copac_settings, "model_recorded", &CopacSettings::model, &BrainModelSettings::recorded,
               "f-hat also reads the electrodes' recording of M1 (docs/spec.md §11.8; without Q calibration)");
  const auto calibration = &CopacSettings::calibration;
  DefPartField(copac_settings, "calibration_warmup_steps", calibration, &QCalibrationSettings::warmup_steps);
  DefPartField(copac_settings, "calibration_episodes", calibration, &QCalibrationSettings::episodes_per_phase);
  DefPartField(copac_settings, "calibration_fit_period", calibration, &QCalibrationSettings::fit_period);
  DefPartField(copac_settings, "calibration_first_episode", calibration, &QCalibrationSettings::first_episode,
               "the first real episode after which a calibration phase runs (docs/spec.md §7: 4)");
  DefPartField(copac_settings, "calibration_gamma", calibration, &QCalibrationSettings::gamma);
  copac_settings.def_property(
      "calibration_lr", [](const CopacSettings& s) { return Decimal(s.calibration.lr); },
      [](CopacSettings& s, float v) { s.calibration.lr = v; });
  DefPartField(copac_settings, "calibration_max_epochs", calibration, &QCalibrationSettings::max_epochs);
  DefPartField(copac_settings, "calibration_patience", calibration, &QCalibrationSettings::patience);
  DefPartField(copac_settings, "calibration_min_improvement", calibration, &QCalibrationSettings::min_improvement);
  copac_settings
      // pickle: the fields Python can set (every other field keeps its default), floats unrounded
      .def(py::pickle(
          [](const CopacSettings& s) {
            const QCalibrationSettings& c = s.calibration;
            return py::make_tuple(s.search, BrainModelFitterName(s.model.fitter), s.grid_points, s.target_grid_points,
                                  s.q_update, s.random_collection, s.model.fit_period, c.warmup_steps,
                                  c.episodes_per_phase, c.fit_period, c.gamma, c.lr, c.max_epochs, c.patience,
                                  c.min_improvement, s.model.previous_action, s.model.recorded, s.collection_noise,
                                  c.first_episode);
          },
          [](const py::tuple& t) {
            // 15 and 18: pickled before the last four and the last field
            if (t.size() != 19 && t.size() != 18 && t.size() != 15)
              throw std::runtime_error("a pickled CopacSettings has 19 fields, got " + std::to_string(t.size()));
            CopacSettings s;
            s.search = t[0].cast<std::string>();
            s.model.fitter = ParseBrainModelFitter(t[1].cast<std::string>());
            s.grid_points = t[2].cast<int>();
            s.target_grid_points = t[3].cast<int>();
            s.q_update = t[4].cast<bool>();
            s.random_collection = t[5].cast<bool>();
            s.model.fit_period = t[6].cast<int>();
            QCalibrationSettings& c = s.calibration;
            c.warmup_steps = t[7].cast<int>();
            c.episodes_per_phase = t[8].cast<int>();
            c.fit_period = t[9].cast<int>();
            c.gamma = t[10].cast<double>();
            c.lr = t[11].cast<float>();
            c.max_epochs = t[12].cast<int>();
            c.patience = t[13].cast<int>();
            c.min_improvement = t[14].cast<double>();
            if (t.size() >= 18) {
              s.model.previous_action = t[15].cast<bool>();
              s.model.recorded = t[16].cast<bool>();
              s.collection_noise = t[17].cast<double>();
            }
            if (t.size() == 19) c.first_episode = t[18].cast<int>();
            s.Validate();
            return s;
          }))
      .def("as_dict", [](const CopacSettings& s) { return RecordToDict(s.Record()); });

  py::class_<StimulationPolicy>(m, "StimulationPolicy", "a coprocessor the online protocol drives")
      .def(
          "act",
          [](StimulationPolicy& self, const DoubleArray& obs, bool training) {
            auto o = Vector1d(obs, "obs");
            CheckSize(o, self.obs_dim(), "obs");
            sim::Vec stim(self.stim_dim());
            self.Act(o.data(), training, stim.data());
            return stim;
          },
          py::arg("obs"), py::arg("training") = false, "the stimulation for obs")
      .def(
          "observe",
          [](StimulationPolicy& self, const DoubleArray& obs, const DoubleArray& applied_stim,
             const DoubleArray& world_action, double reward, const DoubleArray& next_obs, bool terminated,
             bool truncated, int act_dim) {
            auto o = Vector1d(obs, "obs"), c = Vector1d(applied_stim, "applied_stim");
            auto a = Vector1d(world_action, "world_action"), o2 = Vector1d(next_obs, "next_obs");
            CheckSize(o, self.obs_dim(), "obs");
            CheckSize(c, self.stim_dim(), "applied_stim");
            CheckSize(a, act_dim, "world_action");
            CheckSize(o2, self.obs_dim(), "next_obs");
            py::gil_scoped_release release;
            self.Observe(Transition{o.data(), c.data(), a.data(), reward, o2.data(), terminated, truncated});
          },
          py::arg("obs"), py::arg("applied_stim"), py::arg("world_action"), py::arg("reward"), py::arg("next_obs"),
          py::arg("terminated"), py::arg("truncated"), py::arg("act_dim"),
          "one real step of an online episode (for episodes driven from Python); terminated: a true end of "
          "the MDP, truncated: a time limit")
      .def(
          "perceive",
          [](StimulationPolicy& self, std::optional<DoubleArray> world_action, std::optional<DoubleArray> recorded,
             bool episode_over) {
            sim::Vec a, r;
            if (world_action) a = Vector1d(*world_action, "world_action");
            if (recorded) r = Vector1d(*recorded, "recorded");
            self.Perceive(Percept{world_action ? a.data() : nullptr, recorded ? r.data() : nullptr,
                                  static_cast<int>(r.size()), episode_over});
          },
          py::arg("world_action") = py::none(), py::arg("recorded") = py::none(), py::arg("episode_over") = false,
          "after every reset (world_action None) and every step (after observe) of an episode driven from Python, "
          "training or evaluation: the step's world action and the electrodes' recording (None for an MLP brain); "
          "a CopAC agent whose f-hat reads them needs it")
      .def(
          "end_episode",
          [](StimulationPolicy& self) {
            // a calibration phase on a Python task (PythonTask) takes the GIL back for each call into Python
            py::gil_scoped_release release;
            self.EndEpisode();
          },
          "after each online episode driven from Python")
      .def(
          "save_state",
          [](const StimulationPolicy& self, const std::string& path) {
            py::gil_scoped_release release;
            SavePolicyState(self, path);
          },
          py::arg("path"),
          "writes the learner state later online episodes depend on (networks, optimisers, buffers, RNG "
          "engines, counters) to a checksummed file, atomically (temporary file + rename); call between episodes")
      .def(
          "load_state",
          [](StimulationPolicy& self, const std::string& path) {
            py::gil_scoped_release release;
            LoadPolicyState(self, path);
          },
          py::arg("path"),
          "restores save_state's file into a policy built with the same arguments; RuntimeError naming the "
          "file and what differs on a corrupt file or another policy kind, dimension or network size (the "
          "policy is then unusable)")
      .def_property_readonly("obs_dim", &StimulationPolicy::obs_dim)
      .def_property_readonly("stim_dim", &StimulationPolicy::stim_dim);
  py::class_<ZeroStimulation, StimulationPolicy>(m, "ZeroStimulation", "no stimulation (the reference lines)")
      .def(py::init<int, int>(), py::arg("obs_dim"), py::arg("stim_dim"));

  py::class_<CopacAgent, StimulationPolicy>(m, "CopacAgent", "CopAC (Algorithm 1) and its ablations.")
      .def(py::init([](const std::string& task_id, const std::string& model_root, int stim_dim, const nn::Mlp& q1,
                       const nn::Mlp& q2, safety::EnvelopeSettings envelope, CopacSettings settings, uint64_t seed) {
             auto task = sim::MakeTask(task_id, model_root);
             auto model_task = settings.q_update ? sim::MakeTask(task_id, model_root) : nullptr;
             return std::make_unique<CopacAgent>(task->spec(), stim_dim, q1, q2, std::move(model_task), envelope,
                                                 settings, seed);
           }),
           py::arg("task_id"), py::arg("model_root"), py::arg("stim_dim"), py::arg("q1"), py::arg("q2"),
           py::arg("envelope"), py::arg("settings"), py::arg("seed"))
      .def_static(
          "for_python_task",
          [](int obs_dim, const DoubleArray& act_low, const DoubleArray& act_high, int stim_dim, const nn::Mlp& q1,
             const nn::Mlp& q2, safety::EnvelopeSettings envelope, CopacSettings settings, uint64_t seed,
             py::object model_task) {
            sim::TaskSpec spec = PythonTaskSpec(obs_dim, act_low, act_high);
            std::unique_ptr<sim::Task> mhat_task;
            if (!model_task.is_none()) {
              mhat_task = std::make_unique<PythonTask>(model_task);
              CheckSameTask(spec, mhat_task->spec());
              spec = mhat_task->spec();  // the id and time limit M-hat episodes need
            }
            if (settings.q_update && !mhat_task) {
              throw py::value_error(
                  "Q calibration steps M-hat: pass model_task, a separate instance of the Python "
                  "task (copac_cpp.make_task(task_id)), or use CopacSettings('copac-no-qupdate')");
            }
            if (!settings.q_update) mhat_task.reset();
            return std::make_unique<CopacAgent>(spec, stim_dim, q1, q2, std::move(mhat_task), envelope, settings, seed);
          },
          py::arg("obs_dim"), py::arg("act_low"), py::arg("act_high"), py::arg("stim_dim"), py::arg("q1"),
          py::arg("q2"), py::arg("envelope"), py::arg("settings"), py::arg("seed"), py::arg("model_task") = py::none(),
          "an agent for a task stepped from Python (LunarLander). Q calibration steps M-hat on model_task, a "
          "separate instance of that task (not the one real episodes run on) called back from C++")
      .def(
          "finish",
          [](CopacAgent& self) {
            py::gil_scoped_release release;
            self.Finish();
          },
          "the f-hat fit after the last episode")
      .def_property_readonly("settings", &CopacAgent::settings)
      .def_property_readonly(
          "brain_model", [](CopacAgent& self) { return self.brain_model().net(); }, "a copy of f-hat")
      .def(
          "critic",
          [](const CopacAgent& self, int i) {
            if (i != 0 && i != 1) throw py::index_error("critic index should be 0 or 1");
            return self.critic(i);
          },
          py::arg("i"), "a copy of (calibrated) critic i")
      .def_property_readonly("counters", [](const CopacAgent& self) {
        const CopacCounters& c = self.counters();
        py::dict d;
        d["real_steps"] = c.real_steps;
        d["model_fits"] = c.model_fits;
        d["model_fits_not_converged"] = c.model_fits_not_converged;
        d["model_fit_s"] = c.model_fit_s;
        d["search_not_converged"] = self.search_not_converged();
        d["model_steps"] = c.model_steps;
        d["dropped_nonfinite"] = c.dropped_nonfinite;
        d["calibration_fits"] = c.calibration_fits;
        d["last_model_loss"] = c.last_model_loss;
        d["last_calibration_loss"] = c.last_calibration_loss;
        return d;
      });

  py::class_<InverseModelPolicy, StimulationPolicy>(m, "InverseModelPolicy",
                                                    "the inverse-brain-model baseline: c = f_hat^-1(s, pi(s))")
      .def(py::init([](const std::string& task_id, const std::string& model_root, int stim_dim, double amplitude,
                       const nn::Mlp& world_actor, uint64_t seed) {
             auto task = sim::MakeTask(task_id, model_root);
             return std::make_unique<InverseModelPolicy>(task->spec(), stim_dim, amplitude, world_actor,
                                                         BrainModelSettings{}, seed);
           }),
           py::arg("task_id"), py::arg("model_root"), py::arg("stim_dim"), py::arg("amplitude"), py::arg("world_actor"),
           py::arg("seed"))
      .def_static(
          "for_python_task",
          [](int obs_dim, const DoubleArray& act_low, const DoubleArray& act_high, int stim_dim, double amplitude,
             const nn::Mlp& world_actor, uint64_t seed) {
            return std::make_unique<InverseModelPolicy>(PythonTaskSpec(obs_dim, act_low, act_high), stim_dim, amplitude,
                                                        world_actor, BrainModelSettings{}, seed);
          },
          py::arg("obs_dim"), py::arg("act_low"), py::arg("act_high"), py::arg("stim_dim"), py::arg("amplitude"),
          py::arg("world_actor"), py::arg("seed"))
      .def("finish", [](InverseModelPolicy& self) {
        py::gil_scoped_release release;
        self.Finish();
      });

  py::class_<SacStimulationPolicy, StimulationPolicy>(
      m, "SacStimulationPolicy",
      "the SAC coprocessor baseline: SAC acting on the stimulation box, learning from every real step")
      .def(py::init([](int obs_dim, int stim_dim, safety::EnvelopeSettings envelope, rl::SacSettings settings) {
             return std::make_unique<SacStimulationPolicy>(obs_dim, stim_dim, envelope, std::move(settings));
           }),
           py::arg("obs_dim"), py::arg("stim_dim"), py::arg("envelope"), py::arg("settings"))
      .def(
          "finish", [](SacStimulationPolicy&) {}, "nothing to do: SAC learns at every real step")
      .def_property_readonly("settings", [](SacStimulationPolicy& self) { return self.sac().settings(); })
      .def_property_readonly("amplitude", &SacStimulationPolicy::amplitude)
      .def_property_readonly(
          "counters",
          [](const SacStimulationPolicy& self) {
            const SacStimulationCounters& c = self.counters();
            py::dict d;
            d["real_steps"] = c.real_steps;
            d["updates"] = c.updates;
            d["episodes"] = c.episodes;
            AddSacLosses(d, c.last_update);
            return d;
          },
          "counts, and the last gradient step's losses, temperature and entropy");

  m.def("stim_search_names", &StimSearchNames, "the registered stimulation searches (copac/stim_search.h)");
  m.def(
      "run_episode",
      [](CoprocessorMdp& mdp, StimulationPolicy& policy, uint64_t seed, bool training) {
        const EpisodeResult r = WithoutGil([&] { return RunEpisode(mdp, policy, seed, training); });
        py::dict d;
        d["return"] = r.episode_return;
        d["steps"] = r.steps;
        d["envelope_events"] = r.envelope_events;
        d["unstable"] = r.unstable;
        return d;
      },
      py::arg("mdp"), py::arg("policy"), py::arg("seed"), py::arg("training"),
      "one episode of M-bar; training: the policy sees every transition and the episode's end");
  m.def(
      "evaluate",
      [](CoprocessorMdp& mdp, StimulationPolicy& policy, int episodes, uint64_t first_seed) {
        const Evaluation e = WithoutGil([&] { return Evaluate(mdp, policy, episodes, first_seed); });
        return py::make_tuple(e.mean, e.std, e.returns);
      },
      py::arg("mdp"), py::arg("policy"), py::arg("episodes"), py::arg("first_seed"),
      "deterministic episodes with seeds first_seed.. -> (mean, std, returns)");
  AddCopy<CopacSettings>(m, "CopacSettings");
}

}  // namespace copac::bindings
