// The objects fuzz_policy_state and fuzz_mbar_state restore into, shared with make_seed_corpus so
// that every seed is a state these same objects saved after real episodes. The configurations
// are small on purpose: Pendulum-v1 cut to 10-step episodes, learners a few units wide, the
// packaged Pendulum actor and critics (32-32, 5 KB each): the states stay a few kilobytes
// (libFuzzer's speed falls with the input's size) and an input that is accepted can act,
// observe and end an episode in well under a millisecond, so the long runs reach 10^6.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "brain/mlp_brain.h"
#include "brain/modular_rnn.h"
#include "brain/mrnn_brain.h"
#include "copac/copac_agent.h"
#include "copac/coprocessor.h"
#include "copac/inverse_model_policy.h"
#include "copac/mbpo_stimulation_policy.h"
#include "copac/sac_stimulation_policy.h"
#include "nn/mlp.h"
#include "sim/registry.h"

namespace copac::fuzz {

constexpr int kEpisodeSteps = 10;  // the time limit of every Pendulum episode here
constexpr int kStimDim = 2;
constexpr int kPolicyKinds = 4;  // CopAC, SAC, MBPO, inverse model: the checkpointable learners
inline const char* PolicyKindName(int kind) {
  static const char* const kNames[kPolicyKinds] = {"copac", "sac", "mbpo", "inverse"};
  return kNames[kind];
}

// Pendulum-v1 with the short time limit.
inline std::unique_ptr<sim::Task> ShortPendulum() {
  auto task = sim::MakeTask("Pendulum-v1", "");
  task->SetTimeLimit(kEpisodeSteps);
  return task;
}

// The packaged Pendulum networks, read once.
struct PendulumNets {
  nn::Mlp actor, q1, q2;
  sim::TaskSpec spec;  // Pendulum's, with the short time limit (CopAC's M-hat episodes follow it)
};
inline const PendulumNets& Nets() {
  static const PendulumNets nets = [] {
    const std::string dir = std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/";
    return PendulumNets{nn::Mlp::Load(dir + "actor.mlp"), nn::Mlp::Load(dir + "critic0.mlp"),
                        nn::Mlp::Load(dir + "critic1.mlp"), ShortPendulum()->spec()};
  }();
  return nets;
}

inline BrainModelSettings SmallBrainModel() {
  BrainModelSettings s;
  s.hidden = {8};
  s.max_epochs = 3;
  s.fit_period = 5;
  return s;
}

// kind: 0 CopAC (with Q calibration, from the second episode), 1 SAC, 2 MBPO, 3 inverse model.
inline std::unique_ptr<StimulationPolicy> MakePolicy(int kind) {
  const PendulumNets& nets = Nets();
  const safety::EnvelopeSettings envelope{};  // amplitude 5
  switch (kind) {
    case 0: {
      CopacSettings s;
      s.model = SmallBrainModel();
      s.calibration.first_episode = 2;
      s.calibration.warmup_steps = 5;
      s.calibration.episodes_per_phase = 1;
      s.calibration.fit_period = 5;
      s.calibration.max_epochs = 2;
      return std::make_unique<CopacAgent>(nets.spec, kStimDim, nets.q1, nets.q2, ShortPendulum(), envelope, s, 3);
    }
    case 1: {
      rl::SacSettings s;
      s.hidden = {8, 8};
      s.buffer_size = 24;  // wrapped by the seeds after three episodes
      s.learning_starts = 5;
      s.batch_size = 4;
      s.seed = 5;
      return std::make_unique<SacStimulationPolicy>(nets.spec.obs_dim, kStimDim, envelope, s);
    }
    case 2: {
      MbpoSettings s;
      s.model.hidden = {8};
      s.model.members = 2;
      s.model.elites = 1;
      s.model.batch_size = 4;
      s.model.max_epochs = 2;
      s.sac.hidden = {8, 8};
      s.sac.buffer_size = 32;
      s.sac.batch_size = 4;
      s.model_train_period = 5;
      s.rollouts_per_step = 2;
      s.updates_per_step = 1;
      s.horizon_min_epoch = 1;  // the horizon grows within the seeds' episodes
      s.horizon_max_epoch = 3;
      s.horizon_max = 3;
      s.real_buffer_size = 12;  // wrapped by the seeds
      s.seed = 6;
      return std::make_unique<MbpoStimulationPolicy>("Pendulum-v1", nets.spec.obs_dim, kStimDim, envelope, s);
    }
    default:
      return std::make_unique<InverseModelPolicy>(nets.spec, kStimDim, envelope.amplitude, nets.actor,
                                                  SmallBrainModel(), 4);
  }
}

// The M-bars: 0 the packaged Pendulum actor as a lesioned MLP brain (stateless), 1 a small modular
// RNN brain (20 units a module) on 16 electrodes (recurrent: its state is checked by MrnnBrain::CheckState). Both
// behind an envelope with a slew limit and a charge budget, whose state is in the M-bar's too.
constexpr int kMbarKinds = 2;
inline const safety::EnvelopeSettings& MbarEnvelope() {
  static const safety::EnvelopeSettings envelope{5.0, 1.0, 40.0};
  return envelope;
}
inline std::unique_ptr<CoprocessorMdp> MakeMbar(int kind) {
  const PendulumNets& nets = Nets();
  const std::vector<double>& low = nets.spec.act_low;
  const std::vector<double>& high = nets.spec.act_high;
  if (kind == 0) {
    auto brain = std::make_unique<brain::MlpBrain>(nets.actor, low, high, brain::MlpBrainSettings{0.5, 0, kStimDim, 0});
    return std::make_unique<CoprocessorMdp>(ShortPendulum(), std::move(brain), MbarEnvelope());
  }
  static const brain::ModularRnn rnn = [&nets] {
    brain::ModularRnnSettings s;
    s.units_per_module = 20;  // the "bryan" preset places 16 electrodes on at least 17 units
    s.head_hidden = {8};
    brain::ModularRnn made(nets.spec.obs_dim, nets.spec.act_dim, s);
    made.SilenceFraction(brain::Module::kM1, 0.25, 1);  // silenced units: activity there is refused
    return made;
  }();
  auto brain = std::make_unique<brain::MrnnBrain>(rnn, low, high, brain::ElectrodePreset("bryan", 16));
  return std::make_unique<CoprocessorMdp>(ShortPendulum(), std::move(brain), MbarEnvelope());
}

}  // namespace copac::fuzz
