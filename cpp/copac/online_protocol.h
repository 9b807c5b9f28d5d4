// The online protocol of docs/spec.md §10 on M-bar: real episodes in which a stimulation policy acts and
// learns, and evaluation episodes (deterministic, on a separate M-bar with the same brain).
#pragma once

#include <cstdint>
#include <vector>

#include "copac/coprocessor.h"
#include "copac/stimulation_policy.h"

namespace copac {

struct EpisodeResult {
  double episode_return = 0.0;
  int steps = 0;
  long envelope_events = 0;  // stimulations the safety envelope changed
  bool unstable = false;     // MuJoCo reset itself and the episode was cut short
};

// One episode from Reset(seed). training: the policy may explore and sees every transition
// (Observe after each step, EndEpisode at the end); otherwise it only acts.
EpisodeResult RunEpisode(CoprocessorMdp& mdp, StimulationPolicy& policy, uint64_t seed, bool training);

struct Evaluation {
  double mean = 0.0, std = 0.0;  // population std over the episodes
  std::vector<double> returns;
};

// `episodes` evaluation episodes with seeds first_seed, first_seed + 1, ...: the same episodes
// for every method and every evaluation.
Evaluation Evaluate(CoprocessorMdp& mdp, StimulationPolicy& policy, int episodes, uint64_t first_seed);

}  // namespace copac
