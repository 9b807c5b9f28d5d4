// copac::controller::Controller: the decision step a stimulator runs (docs/design.md,
// "Deployable controller"). Observation in, stimulation out: the screened gradient search of
// copac/screened_ascent.h maximises min(Q1, Q2)(s, f_hat(s, c)) over the stimulation box, and the
// result passes the safety envelope (safety/stim_envelope.h) before it leaves.
//
// Init loads f-hat and the twin world critics from MLP files (treated as untrusted) and sizes
// every buffer; Step then neither allocates, nor throws, nor locks: failures are status codes.
// Links Eigen and the envelope only: no Python, no MuJoCo, no BLAS, no training code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "controller/fixed_mlp.h"
#include "controller/fixed_objective.h"
#include "controller/status.h"
#include "copac/screened_ascent.h"
#include "safety/stim_envelope.h"

namespace copac::controller {

struct ControllerSettings {
  int stim_dim = 2;                   // stimulation channels; f-hat's input is obs_dim + stim_dim
  ScreenedAscentShape search;         // the agent's defaults (copac::GradientSearchSettings)
  uint64_t search_seed = 0;           // places the screening points, as GradientSearchSettings.seed
  safety::EnvelopeSettings envelope;  // its amplitude is also the search box's half-width
  // kOk, or kBadSettings with *error naming the field, its bound and its value.
  Status Check(std::string* error) const;
};

// Where the networks are: f-hat (an nn::Mlp file, e.g. BrainModel::Save's) and the twin critics.
struct ControllerFiles {
  std::string f_hat, critic0, critic1;
};
// models/world/<task>/critic{0,1}.mlp under `models_dir`, with the given f-hat file.
ControllerFiles WorldCriticFiles(const std::string& models_dir, const std::string& task, const std::string& f_hat);

// What one Step did besides its status.
struct StepReport {
  float value = 0.0f;             // the objective of the searched stimulation (before the envelope)
  bool envelope_changed = false;  // the envelope altered it (slew, budget or non-finite)
};

class Controller {
 public:
  // Loads and checks the networks, then sizes everything Step uses and runs one warm-up
  // decision (first-use initialisation inside Eigen happens here, not in Step). On failure the
  // controller stays uninitialised and *error names the file or field.
  Status Init(const ControllerSettings& settings, const ControllerFiles& files, std::string* error);
  // The same from networks already in memory.
  Status Init(const ControllerSettings& settings, FixedMlp f_hat, FixedMlp q1, FixedMlp q2, std::string* error);

  // obs: obs_dim() entries; writes stim_dim() entries, always inside the envelope (zero for a
  // non-finite observation or before Init).
  Status Step(const double* obs, double* stim, StepReport* report = nullptr) noexcept;
  // The search of a Step at obs with its result thrown away: the envelope, and so the next Step,
  // is untouched. A loop that sleeps between periods calls it shortly before its next sample
  // (e.g. with the last observation), so that the sleep's other work on the core has not left
  // the networks and buffers out of the caches when the sample arrives: the cold decision costs
  // about twice the warm one (examples/firmware_loop.cc, --rehearse-us).
  Status Rehearse(const double* obs) noexcept;
  // J(stim) = min(Q1, Q2)(obs, f_hat(obs, stim)) for one stimulation (stim_dim entries), without
  // searching or touching the envelope: for checking the numerics against another build.
  Status Objective(const double* obs, const double* stim, float* value) noexcept;
  // A new episode for the envelope: previous stimulation zero, the whole charge budget left.
  void ResetEpisode() noexcept;

  bool ready() const { return ready_; }
  int obs_dim() const { return obs_dim_; }
  int stim_dim() const { return stim_dim_; }
  int act_dim() const { return act_dim_; }
  const ControllerSettings& settings() const { return settings_; }
  // The static footprint: the networks' parameters and every buffer Step touches.
  size_t parameter_bytes() const;
  size_t buffer_bytes() const;

 private:
  // The search at a finite obs: the best stimulation into raw_ (before the envelope), its value.
  float Search(const double* obs) noexcept;

  ControllerSettings settings_;
  bool ready_ = false;
  int obs_dim_ = 0, stim_dim_ = 0, act_dim_ = 0;
  FixedMlp f_hat_, q_[2];
  nn::Matrix points_, single_c_;
  FixedObjective screen_, climb_, single_;
  ScreenedAscentScratch scratch_;
  std::vector<double> raw_, not_finite_;
  std::optional<safety::StimEnvelope> envelope_;
};

}  // namespace copac::controller
