// Python face of cpp/rl: SAC settings, the learner (for Python-driven loops) and the C++
// trainer over C++ tasks (chunks run with the GIL released).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "settings_keywords.h"
#include "rl/sac_trainer.h"
#include "sim/registry.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Checks a 1-D finite vector of `size` entries and returns its data.
const double* CheckedVector(const DoubleArray& array, long size, const char* what) {
  if (array.ndim() != 1 || array.shape(0) != size) {
    throw py::value_error(std::string(what) + " should be a 1-D array of size " + std::to_string(size) +
                          ", got shape with " + std::to_string(array.ndim()) + " dimensions and " +
                          std::to_string(array.size()) + " entries");
  }
  for (long i = 0; i < size; ++i) {
    if (!std::isfinite(array.data()[i])) {
      throw py::value_error(std::string(what) + "[" + std::to_string(i) + "] is not finite");
    }
  }
  return array.data();
}

py::dict StatsDict(const rl::SacUpdateStats& s) {
  py::dict d;
  AddSacLosses(d, s);
  return d;
}

py::dict ChunkDict(const rl::TrainerChunk& c) {
  py::dict d;
  d["env_steps"] = c.env_steps;
  d["updates"] = c.updates;
  d["episode_returns"] = c.episode_returns;
  d["episode_lengths"] = c.episode_lengths;
  d["episode_end_steps"] = c.episode_end_steps;
  AddSacLosses(d, c);  // the means over the chunk's updates
  return d;
}

}  // namespace

void BindRl(py::module_& m) {
  py::class_<rl::SacSettings> sac_settings(m, "SacSettings", "SAC hyperparameters (Stable-Baselines3 defaults).");
  ActorCriticKeywords<rl::SacSettings>("SacSettings")
      .Field("buffer_size", &rl::SacSettings::buffer_size)
      .Field("learning_starts", &rl::SacSettings::learning_starts)
      .Keyword("target_entropy", py::none(),  // None: -act_dim, SB3's default
               [](rl::SacSettings& s, py::handle v) {
                 s.target_entropy_set = !v.is_none();
                 if (s.target_entropy_set) s.target_entropy = v.cast<float>();
               })
      .Field("gradient_steps", &rl::SacSettings::gradient_steps)
      .Field("target_update_interval", &rl::SacSettings::target_update_interval)
      .Def(sac_settings);
  sac_settings
      .def(
          "as_dict", [](const rl::SacSettings& s) { return RecordToDict(s.Record()); },
          "the settings for config files (float32 values as the decimals they were written as)")
      // pickle: the checkpoint record, then the two fields checkpoints leave out
      .def(py::pickle(
          [](const rl::SacSettings& s) {
            nn::BinaryWriter out;
            rl::WriteSacSettings(out, s);
            out.WriteI32(s.target_update_interval);
            out.WriteI32(s.threads);
            return py::bytes(out.bytes());
          },
          [](const py::bytes& state) {
            nn::BinaryReader in(std::string(state), "pickled SacSettings");
            rl::SacSettings s = rl::ReadSacSettings(in);
            s.target_update_interval = in.ReadI32();
            s.threads = in.ReadI32();
            in.ExpectEnd();
            s.Validate();
            return s;
          }));

  py::class_<rl::Sac> sac(m, "Sac", "SAC learner in [-1, 1] action units, for loops driven from Python.");
  DefActorCriticAccessors(sac);
  sac.def(py::init<int, int, rl::SacSettings>(), py::arg("obs_dim"), py::arg("act_dim"), py::arg("settings"))
      .def(
          "act",
          [](rl::Sac& self, const DoubleArray& obs, bool deterministic) {
            Eigen::VectorXd action(self.act_dim());
            self.Act(CheckedVector(obs, self.obs_dim(), "obs"), deterministic, action.data());
            return action;
          },
          py::arg("obs"), py::arg("deterministic") = false)
      .def("random_action",
           [](rl::Sac& self) {
             Eigen::VectorXd action(self.act_dim());
             self.RandomAction(action.data());
             return action;
           })
      .def(
          "observe",
          [](rl::Sac& self, const DoubleArray& obs, const DoubleArray& action, double reward,
             const DoubleArray& next_obs, bool terminated) {
            if (!std::isfinite(reward)) throw py::value_error("reward is not finite");
            self.Observe(CheckedVector(obs, self.obs_dim(), "obs"), CheckedVector(action, self.act_dim(), "action"),
                         reward, CheckedVector(next_obs, self.obs_dim(), "next_obs"), terminated);
          },
          py::arg("obs"), py::arg("action"), py::arg("reward"), py::arg("next_obs"), py::arg("terminated"))
      .def("update",
           [](rl::Sac& self) {
             const rl::SacUpdateStats stats = WithoutGil([&] { return self.Update(); });
             return StatsDict(stats);
           })
      .def("q_value", &rl::Sac::QValue, py::arg("obs"), py::arg("action"),
           "min(Q1, Q2) for a batch; actions in [-1, 1] units")
      .def_property_readonly("buffer_size", [](const rl::Sac& s) { return s.buffer().size(); })
      .def("save", &rl::Sac::Save, py::arg("path"), py::arg("with_buffer") = false)
      .def("load", &rl::Sac::Load, py::arg("path"));

  py::class_<rl::SacTrainer>(m, "SacTrainer", "SAC over a C++ task, run in chunks with the GIL released.")
      .def(py::init([](const std::string& task_id, const std::string& model_root, rl::SacSettings settings) {
             return std::make_unique<rl::SacTrainer>(sim::MakeTask(task_id, model_root), settings);
           }),
           py::arg("task_id"), py::arg("model_root"), py::arg("settings"))
      .def(
          "run",
          [](rl::SacTrainer& self, long steps) {
            if (steps < 0) throw py::value_error("steps should be >= 0");
            const rl::TrainerChunk chunk = WithoutGil([&] { return self.Run(steps); });
            return ChunkDict(chunk);
          },
          py::arg("steps"), "runs env steps with updates; returns the chunk's statistics")
      .def(
          "evaluate",
          [](rl::SacTrainer& self, sim::Task& task, int episodes, uint64_t seed) {
            if (episodes <= 0) throw py::value_error("episodes should be positive");
            py::gil_scoped_release release;
            return self.Evaluate(task, episodes, seed);
          },
          py::arg("task"), py::arg("episodes"), py::arg("seed"), "returns of deterministic episodes")
      .def("save", &rl::SacTrainer::Save, py::arg("path"), py::arg("with_buffer") = true)
      .def_static(
          "load",
          [](const std::string& path, const std::string& task_id, const std::string& model_root, int threads,
             long buffer_size) {
            return rl::SacTrainer::Load(path, sim::MakeTask(task_id, model_root),
                                        rl::ResumeOptions{threads, buffer_size});
          },
          py::arg("path"), py::arg("task_id"), py::arg("model_root"), py::arg("threads") = 1,
          py::arg("buffer_size") = 0,
          "resumes a saved run, on `threads` cores, its replay buffer grown to buffer_size if larger")
      .def_property_readonly("env_steps", &rl::SacTrainer::env_steps)
      .def_property_readonly("episodes", &rl::SacTrainer::episodes)
      .def_property_readonly(
          "sac", [](rl::SacTrainer& t) -> rl::Sac& { return t.sac(); }, py::return_value_policy::reference_internal);
  AddCopy<rl::SacSettings>(m, "SacSettings");
}

}  // namespace copac::bindings
