#include "brain/brain_spec.h"

#include <filesystem>

#include "base/field_check.h"
#include "sim/mujoco_guard.h"

namespace copac::brain {

void BrainSpec::Validate() const {
  const FieldCheck check("BrainSpec");
  check.Require(!task_id.empty(), "task_id", "a task id", "an empty string");
  check.Require(!network_roots.empty(), "network_roots", "at least one directory", "none");
  check.Require(lesion >= 0 && lesion <= 1, "lesion", "in [0, 1]", lesion);
  check.Require(stim_dim >= 1, "stim_dim", ">= 1", stim_dim);
  if (electrode_layout) {
    electrode_layout->Validate();
    check.Require(electrode_layout->count() == stim_dim, "stim_dim",
                  "the electrode layout's count, " + std::to_string(electrode_layout->count()), stim_dim);
  } else {
    check.Require(electrode_preset == "icml" || electrode_preset == "bryan", "electrode_preset",
                  "icml or bryan (or give electrode_layout)", "'" + electrode_preset + "'");
    // bryan's electrodes are sixteen whatever d is (docs/spec.md §3.2)
    check.Require(electrode_preset != "bryan" || stim_dim == 16, "stim_dim",
                  "16 (the 'bryan' electrode preset has 16 electrodes)", stim_dim);
  }
}

std::string FindNetwork(const BrainSpec& spec, const std::string& relative, const std::string& how) {
  for (const std::string& root : spec.network_roots) {
    const std::filesystem::path path = std::filesystem::path(root) / relative;
    if (std::filesystem::exists(path)) return path.string();
  }
  std::string looked;
  for (const std::string& root : spec.network_roots) {
    looked += (looked.empty() ? "" : ", ") + (std::filesystem::path(root) / relative).string();
  }
  throw sim::ModelFileNotFound("no " + relative + " for task " + spec.task_id + ": none of " + looked + " exists; " +
                               how);
}

}  // namespace copac::brain
