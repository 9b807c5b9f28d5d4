// The one way an M-bar is composed (docs/design.md, "The data path of one online run"): a task
// from the task registry, the injured brain from the brain registry, behind the safety envelope.
// Python's make_coprocessor_mdp, the runner, the sweep and the oracles all come through here.
#pragma once

#include <memory>
#include <string>

#include "brain/brain_spec.h"
#include "copac/coprocessor.h"
#include "copac/stimulated_brain.h"
#include "safety/stim_envelope.h"
#include "sim/task.h"

namespace copac {

struct MbarSetup {
  std::string model_root;     // the task's model files (sim::MakeTask's model_root)
  std::string brain = "mlp";  // a name in brain::BrainNames()
  // The task (brain.task_id), where the networks are, the injury, the stimulation channels and
  // the electrodes; validated by brain::BrainSpec::Validate, the one check of the lesion.
  brain::BrainSpec brain_spec;
  safety::EnvelopeSettings envelope;  // every stimulation passes it before the brain sees it

  // Throws std::invalid_argument "MbarSetup.<field> should be <bound>, got <value>" (or
  // "BrainSpec.<field> ..." for the nested spec, validated first).
  void Validate() const;
};

// M-bar for a C++ task: sim::MakeTask(brain_spec.task_id, model_root), brain::MakeBrain(brain,
// brain_spec, its spec), the envelope. Validates `setup` first; throws what those throw.
std::unique_ptr<CoprocessorMdp> MakeCoprocessorMdp(const MbarSetup& setup);

// The same brain behind the same envelope, for a task that is not in the C++ registry (a task
// stepped from Python, such as LunarLander): `task` gives the action box. model_root is unused.
std::unique_ptr<StimulatedBrain> MakeStimulatedBrain(const MbarSetup& setup, const sim::TaskSpec& task);

}  // namespace copac
