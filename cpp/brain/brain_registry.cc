#include "brain/brain_registry.h"

#include <stdexcept>
#include <utility>

#include "brain/mlp_brain.h"
#include "brain/mrnn_brain.h"

namespace copac::brain {
namespace {

// The built-in brains, one line each; RegisterBrain appends.
std::vector<std::pair<std::string, BrainFactory>>& Factories() {
  static std::vector<std::pair<std::string, BrainFactory>> factories = {
      {"mlp", MakeMlpBrain},
      {"mrnn", MakeMrnnBrain},
  };
  return factories;
}

std::string KnownNames() {
  std::string known;
  for (const auto& [name, factory] : Factories()) known += (known.empty() ? "" : ", ") + name;
  return known;
}

}  // namespace

std::unique_ptr<Brain> MakeBrain(const std::string& name, const BrainSpec& spec, const sim::TaskSpec& task) {
  for (const auto& [known, factory] : Factories()) {
    if (known != name) continue;
    spec.Validate();
    return factory(spec, task);
  }
  throw std::invalid_argument("unknown brain '" + name + "' (known: " + KnownNames() + ")");
}

std::vector<std::string> BrainNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Factories()) names.push_back(name);
  return names;
}

void RegisterBrain(const std::string& name, BrainFactory factory) {
  if (name.empty()) throw std::invalid_argument("RegisterBrain: the brain name is empty");
  if (!factory) throw std::invalid_argument("RegisterBrain('" + name + "'): the factory is empty");
  for (const auto& [known, existing] : Factories()) {
    if (known == name) throw std::invalid_argument("RegisterBrain: brain '" + name + "' is already registered");
  }
  Factories().emplace_back(name, std::move(factory));
}

}  // namespace copac::brain
