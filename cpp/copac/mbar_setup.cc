#include "copac/mbar_setup.h"

#include <algorithm>

#include "base/field_check.h"
#include "brain/brain_registry.h"
#include "sim/registry.h"

namespace copac {

void MbarSetup::Validate() const {
  brain_spec.Validate();
  envelope.Validate();
  const FieldCheck check("MbarSetup");
  const std::vector<std::string> names = brain::BrainNames();
  if (std::find(names.begin(), names.end(), brain) == names.end()) {
    std::string known;
    for (const std::string& name : names) known += (known.empty() ? "" : ", ") + name;
    check.Fail("brain", "a registered brain (" + known + ")", "'" + brain + "'");
  }
}

std::unique_ptr<CoprocessorMdp> MakeCoprocessorMdp(const MbarSetup& setup) {
  setup.Validate();
  auto task = sim::MakeTask(setup.brain_spec.task_id, setup.model_root);
  auto brain = brain::MakeBrain(setup.brain, setup.brain_spec, task->spec());
  return std::make_unique<CoprocessorMdp>(std::move(task), std::move(brain), setup.envelope);
}

std::unique_ptr<StimulatedBrain> MakeStimulatedBrain(const MbarSetup& setup, const sim::TaskSpec& task) {
  setup.Validate();
  return std::make_unique<StimulatedBrain>(brain::MakeBrain(setup.brain, setup.brain_spec, task), setup.envelope);
}

}  // namespace copac
