// Python face of the MBPO coprocessor baseline: its settings and the policy the online protocol
// drives (copac/mbpo_stimulation_policy.h).
#include <pybind11/stl.h>

#include "bind.h"
#include "copac/mbpo_stimulation_policy.h"

namespace py = pybind11;

namespace copac::bindings {

void BindMbpo(py::module_& m) {
  const MbpoSettings d;  // the defaults of docs/spec.md §9
  py::class_<MbpoSettings>(m, "MbpoSettings", "MBPO hyperparameters (docs/spec.md §9, mbrl-lib where it is silent).")
      .def(py::init([](int members, int elites, std::vector<int> model_hidden, float model_lr, float weight_decay,
                       int model_batch_size, double holdout_ratio, int patience, int max_epochs, int model_train_period,
                       int rollouts_per_step, int updates_per_step, int horizon_min, int horizon_max,
                       int horizon_min_epoch, int horizon_max_epoch, long real_buffer_size, std::vector<int> sac_hidden,
                       int sac_batch_size, long model_buffer_size, float alpha, int target_update_interval, int threads,
                       uint64_t seed) {
             MbpoSettings s;
             s.model.members = members;
             s.model.elites = elites;
             s.model.hidden = std::move(model_hidden);
             s.model.lr = model_lr;
             s.model.weight_decay = weight_decay;
             s.model.batch_size = model_batch_size;
             s.model.holdout_ratio = holdout_ratio;
             s.model.patience = patience;
             s.model.max_epochs = max_epochs;
             s.model_train_period = model_train_period;
             s.rollouts_per_step = rollouts_per_step;
             s.updates_per_step = updates_per_step;
             s.horizon_min = horizon_min;
             s.horizon_max = horizon_max;
             s.horizon_min_epoch = horizon_min_epoch;
             s.horizon_max_epoch = horizon_max_epoch;
             s.real_buffer_size = real_buffer_size;
             s.sac.hidden = std::move(sac_hidden);
             s.sac.batch_size = sac_batch_size;
             s.sac.buffer_size = model_buffer_size;
             s.sac.init_alpha = alpha;
             s.sac.target_update_interval = target_update_interval;
             s.sac.threads = threads;
             s.seed = seed;
             s.sac.seed = seed;
             s.Validate();
             return s;
           }),
           py::arg("members") = d.model.members, py::arg("elites") = d.model.elites,
           py::arg("model_hidden") = d.model.hidden, py::arg("model_lr") = d.model.lr,
           py::arg("weight_decay") = d.model.weight_decay, py::arg("model_batch_size") = d.model.batch_size,
           py::arg("holdout_ratio") = d.model.holdout_ratio, py::arg("patience") = d.model.patience,
           py::arg("max_epochs") = d.model.max_epochs, py::arg("model_train_period") = d.model_train_period,
           py::arg("rollouts_per_step") = d.rollouts_per_step, py::arg("updates_per_step") = d.updates_per_step,
           py::arg("horizon_min") = d.horizon_min, py::arg("horizon_max") = d.horizon_max,
           py::arg("horizon_min_epoch") = d.horizon_min_epoch, py::arg("horizon_max_epoch") = d.horizon_max_epoch,
           py::arg("real_buffer_size") = d.real_buffer_size, py::arg("sac_hidden") = d.sac.hidden,
           py::arg("sac_batch_size") = d.sac.batch_size, py::arg("model_buffer_size") = d.sac.buffer_size,
           py::arg("alpha") = d.sac.init_alpha, py::arg("target_update_interval") = d.sac.target_update_interval,
           py::arg("threads") = d.sac.threads, py::arg("seed") = d.seed)
      .def("horizon_at", &MbpoSettings::HorizonAt, py::arg("epoch"), "the rollout horizon at a 1-based epoch")
      .def_property_readonly("rollouts_per_step", [](const MbpoSettings& s) { return s.rollouts_per_step; })
      .def_property_readonly("updates_per_step", [](const MbpoSettings& s) { return s.updates_per_step; })
      .def_property_readonly("model_buffer_size", [](const MbpoSettings& s) { return s.sac.buffer_size; })
      .def(
          "as_dict", [](const MbpoSettings& s) { return RecordToDict(s.Record()); },
          "the settings for config files (float32 values as the decimals they were written as)");

  py::class_<MbpoStimulationPolicy, StimulationPolicy>(
      m, "MbpoStimulationPolicy",
      "the MBPO coprocessor baseline: SAC on the stimulation box, trained on rollouts of a learned model of M-bar")
      .def(py::init([](const std::string& task_id, int obs_dim, int stim_dim, safety::EnvelopeSettings envelope,
                       MbpoSettings settings) {
             return std::make_unique<MbpoStimulationPolicy>(task_id, obs_dim, stim_dim, envelope, std::move(settings));
           }),
           py::arg("task_id"), py::arg("obs_dim"), py::arg("stim_dim"), py::arg("envelope"), py::arg("settings"))
      .def(
          "finish", [](MbpoStimulationPolicy&) {}, "nothing to do: MBPO learns at every real step")
      .def_property_readonly("settings", &MbpoStimulationPolicy::settings)
      .def_property_readonly("amplitude", &MbpoStimulationPolicy::amplitude)
      .def("horizon_at", &MbpoStimulationPolicy::HorizonAt, py::arg("epoch"), "the rollout horizon at a 1-based epoch")
      .def_property_readonly("elites", [](MbpoStimulationPolicy& self) { return self.model().elites(); })
      .def_property_readonly(
          "counters",
          [](const MbpoStimulationPolicy& self) {
            const MbpoCounters& c = self.counters();
            py::dict out;
            out["real_steps"] = c.real_steps;
            out["episodes"] = c.episodes;
            out["model_fits"] = c.model_fits;
            out["model_steps"] = c.model_steps;
            out["dropped_nonfinite"] = c.dropped_nonfinite;
            out["updates"] = c.updates;
            out["horizon"] = c.horizon;
            out["fit_epochs"] = c.last_fit.epochs;
            out["model_train_loss"] = c.last_fit.train_loss;
            out["model_holdout_mse"] = c.last_fit.holdout_mse;
            out["critic_loss"] = c.last_update.critic_loss;
            out["actor_loss"] = c.last_update.actor_loss;
            return out;
          },
          "counts (dropped_nonfinite: model predictions never stored), the last fit's and SAC step's losses");
  AddCopy<MbpoSettings>(m, "MbpoSettings");
}

}  // namespace copac::bindings
