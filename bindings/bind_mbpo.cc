// Python face of the MBPO coprocessor baseline: its settings and the policy the online protocol
// drives (copac/mbpo_stimulation_policy.h).
#include <pybind11/stl.h>

#include "bind.h"
#include "settings_keywords.h"
#include "copac/mbpo_stimulation_policy.h"

namespace py = pybind11;

namespace copac::bindings {

void BindMbpo(py::module_& m) {
  py::class_<MbpoSettings> mbpo_settings(m, "MbpoSettings",
                                         "MBPO hyperparameters (docs/spec.md §9, mbrl-lib where it is silent).");
  const auto model = &MbpoSettings::model;
  const auto sac = &MbpoSettings::sac;
  SettingsKeywords<MbpoSettings>("MbpoSettings")
      .Field("members", model, &MbpoModelSettings::members)
      .Field("elites", model, &MbpoModelSettings::elites)
      .Field("model_hidden", model, &MbpoModelSettings::hidden)
      .Field("model_lr", model, &MbpoModelSettings::lr)
      .Field("weight_decay", model, &MbpoModelSettings::weight_decay)
      .Field("model_batch_size", model, &MbpoModelSettings::batch_size)
      .Field("holdout_ratio", model, &MbpoModelSettings::holdout_ratio)
      .Field("patience", model, &MbpoModelSettings::patience)
      .Field("max_epochs", model, &MbpoModelSettings::max_epochs)
      .Field("model_train_period", &MbpoSettings::model_train_period)
      .Field("rollouts_per_step", &MbpoSettings::rollouts_per_step)
      .Field("updates_per_step", &MbpoSettings::updates_per_step)
      .Field("horizon_min", &MbpoSettings::horizon_min)
      .Field("horizon_max", &MbpoSettings::horizon_max)
      .Field("horizon_min_epoch", &MbpoSettings::horizon_min_epoch)
      .Field("horizon_max_epoch", &MbpoSettings::horizon_max_epoch)
      .Field("real_buffer_size", &MbpoSettings::real_buffer_size)
      .Field("sac_hidden", sac, &rl::SacSettings::hidden)
      .Field("sac_batch_size", sac, &rl::SacSettings::batch_size)
      .Field("model_buffer_size", sac, &rl::SacSettings::buffer_size)
      .Field("alpha", sac, &rl::SacSettings::init_alpha)
      .Field("target_update_interval", sac, &rl::SacSettings::target_update_interval)
      .Field("threads", sac, &rl::SacSettings::threads)
      .Keyword("seed", py::cast(MbpoSettings{}.seed),  // the policy's and its SAC's
               [](MbpoSettings& s, py::handle v) { s.seed = s.sac.seed = v.cast<uint64_t>(); })
      .Def(mbpo_settings);
  mbpo_settings.def("horizon_at", &MbpoSettings::HorizonAt, py::arg("epoch"), "the rollout horizon at a 1-based epoch")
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
