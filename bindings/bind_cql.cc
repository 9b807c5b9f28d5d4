// Python face of the offline critic (docs/spec.md §8): healthy-brain rollouts of a C++ task and the
// CQL-SAC learner; long loops run with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind.h"
#include "settings_keywords.h"
#include "rl/cql.h"
#include "rl/offline_dataset.h"

namespace py = pybind11;

namespace copac::bindings {
namespace {

using nn::Matrix;
using nn::Vector;

Eigen::Map<const Matrix> Rows(const FloatArray& a, long rows, long cols, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols) {
    throw py::value_error(std::string(what) + " should have shape (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + ")");
  }
  return {a.data(), rows, cols};
}

py::dict StatsDict(const rl::CqlUpdateStats& s) {
  py::dict d;
  d["td_loss"] = s.td_loss;
  d["logsumexp"] = s.logsumexp;
  d["data_q"] = s.data_q;
  AddSacLosses(d, s);
  return d;
}

py::array_t<bool> Bools(const std::vector<bool>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto view = out.mutable_unchecked<1>();
  for (size_t i = 0; i < v.size(); ++i) view(static_cast<py::ssize_t>(i)) = v[i];
  return out;
}

}  // namespace

void BindCql(py::module_& m) {
  m.def(
      "collect_rollouts",
      [](sim::Task& task, const nn::Mlp& actor, int episodes, bool sample_actions, uint64_t seed) {
        const rl::RolloutDataset d =
            WithoutGil([&] { return rl::CollectRollouts(task, actor, episodes, sample_actions, seed); });
        py::dict out;
        out["obs"] = d.obs;
        out["action"] = d.action;
        out["reward"] = Vector(d.reward);
        out["next_obs"] = d.next_obs;
        out["terminated"] = Bools(d.terminated);
        out["truncated"] = Bools(d.truncated);
        out["episode_returns"] = d.episode_returns;
        out["episode_lengths"] = d.episode_lengths;
        return out;
      },
      py::arg("task"), py::arg("actor"), py::arg("episodes"), py::arg("sample_actions") = true, py::arg("seed") = 0,
      "episodes of a C++ task driven by a healthy SAC actor (obs -> [mean, log_std]); actions in [-1, 1]");

  py::class_<rl::CqlSettings> cql_settings(m, "CqlSettings", "CQL-SAC hyperparameters (docs/spec.md §8 defaults).");
  ActorCriticKeywords<rl::CqlSettings>("CqlSettings")
      .Field("cql_weight", &rl::CqlSettings::cql_weight)
      .Field("temperature", &rl::CqlSettings::temperature)
      .Field("num_sampled", &rl::CqlSettings::num_sampled)
      .Field("grad_clip", &rl::CqlSettings::grad_clip)
      .Def(cql_settings);
  cql_settings.def("as_dict", [](const rl::CqlSettings& s) { return RecordToDict(s.Record()); });

  py::class_<rl::Cql> cql(m, "Cql", "Offline CQL-SAC learner in [-1, 1] action units.");
  cql.def(py::init<int, int, rl::CqlSettings>(), py::arg("obs_dim"), py::arg("act_dim"), py::arg("settings"))
      .def(
          "set_dataset",
          [](rl::Cql& self, const FloatArray& obs, const FloatArray& action, const FloatArray& reward,
             const FloatArray& next_obs,
             const py::array_t<bool, py::array::c_style | py::array::forcecast>& terminated) {
            const long n = obs.ndim() == 2 ? obs.shape(0) : -1;
            if (n <= 0) throw py::value_error("obs should be a non-empty 2-D array");
            if (reward.ndim() != 1 || reward.shape(0) != n) throw py::value_error("reward should have shape (n,)");
            if (terminated.ndim() != 1 || terminated.shape(0) != n) {
              throw py::value_error("terminated should have shape (n,)");
            }
            std::vector<bool> done(terminated.data(), terminated.data() + n);
            self.SetDataset(Rows(obs, n, self.obs_dim(), "obs"), Rows(action, n, self.act_dim(), "action"),
                            Eigen::Map<const Vector>(reward.data(), n), Rows(next_obs, n, self.obs_dim(), "next_obs"),
                            done);
          },
          py::arg("obs"), py::arg("action"), py::arg("reward"), py::arg("next_obs"), py::arg("terminated"))
      .def("update",
           [](rl::Cql& self) {
             const rl::CqlUpdateStats s = WithoutGil([&] { return self.Update(); });
             return StatsDict(s);
           })
      .def(
          "train",
          [](rl::Cql& self, long steps) {
            if (steps < 1) throw py::value_error("steps should be >= 1");
            rl::CqlUpdateStats mean;
            {
              py::gil_scoped_release release;
              for (long i = 0; i < steps; ++i) {
                const rl::CqlUpdateStats s = self.Update();
                mean.td_loss += s.td_loss / steps;
                mean.logsumexp += s.logsumexp / steps;
                mean.data_q += s.data_q / steps;
                mean.critic_loss += s.critic_loss / steps;
                mean.actor_loss += s.actor_loss / steps;
                mean.alpha += s.alpha / steps;
                mean.entropy += s.entropy / steps;
              }
            }
            return StatsDict(mean);
          },
          py::arg("steps"), "`steps` gradient steps; returns their mean statistics")
      .def("q_value", &rl::Cql::QValue, py::arg("obs"), py::arg("action"), "min(Q1, Q2), actions in [-1, 1]")
      .def(
          "act",
          [](rl::Cql& self, const DoubleArray& obs) {
            if (obs.ndim() != 1 || obs.shape(0) != self.obs_dim()) throw py::value_error("obs has the wrong size");
            Eigen::VectorXd a(self.act_dim());
            self.Act(obs.data(), a.data());
            return a;
          },
          py::arg("obs"), "tanh(mean): the deterministic action in [-1, 1]")
      .def_property_readonly("dataset_size", &rl::Cql::dataset_size);
  DefActorCriticAccessors(cql);
  AddCopy<rl::CqlSettings>(m, "CqlSettings");
}

}  // namespace copac::bindings
