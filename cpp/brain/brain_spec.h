// What a brain factory needs to build a task's injured brain (docs/design.md, "How to add a
// brain"): whose healthy network, where the networks are, the injury and the stimulation.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "brain/electrodes.h"

namespace copac::brain {

struct BrainSpec {
  std::string task_id;                     // whose healthy network (e.g. world/<task_id>/actor.mlp)
  std::vector<std::string> network_roots;  // directories searched in order for that network
  double lesion = 0.0;                     // fraction of the brain the injury takes, in [0, 1]
  uint64_t injury_seed = 0;                // what the lesion takes (nested across lesion sizes)
  int stim_dim = 2;                        // d stimulation channels
  uint64_t stim_seed = 0;                  // what is stimulated, for a brain that chooses it (MLP units)
  // Electrodes, for a brain that has them (the modular RNN): the preset "icml" or "bryan"
  // (docs/spec.md §3.2), unless electrode_layout is given, which then wins.
  std::string electrode_preset = "icml";
  std::optional<ElectrodeLayout> electrode_layout;

  // The one range check of the injury and the stimulation channels: throws std::invalid_argument
  // "BrainSpec.<field> should be <bound>, got <value>".
  void Validate() const;
};

// The first <root>/<relative> of spec.network_roots that exists, else sim::ModelFileNotFound
// (Python: FileNotFoundError) naming every place it looked and `how` to make the file.
std::string FindNetwork(const BrainSpec& spec, const std::string& relative, const std::string& how);

}  // namespace copac::brain
