#include "brain/brain_registry.h"

#include <stdexcept>
#include <utility>

#include "base/named_registry.h"
#include "brain/mlp_brain.h"
#include "brain/mrnn_brain.h"

namespace copac::brain {
namespace {

// The built-in brains, one line each; RegisterBrain appends.
NamedRegistry<BrainFactory>& Factories() {
  static NamedRegistry<BrainFactory> factories("brain",  // in errors
                                               {
                                                   {"mlp", MakeMlpBrain},
                                                   {"mrnn", MakeMrnnBrain},
                                               });
  return factories;
}

}  // namespace

std::unique_ptr<Brain> MakeBrain(const std::string& name, const BrainSpec& spec, const sim::TaskSpec& task) {
  const BrainFactory& factory = Factories().Get(name);
  spec.Validate();
  return factory(spec, task);
}

std::vector<std::string> BrainNames() { return Factories().Names(); }

void RegisterBrain(const std::string& name, BrainFactory factory) {
  Factories().Add("RegisterBrain", name, std::move(factory));
}

}  // namespace copac::brain
