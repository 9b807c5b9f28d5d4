// Brain registry: builds a task's injured brain by name ("mlp", "mrnn", or one a program adds),
// so that composing an M-bar (copac/mbar_setup.h) has no branch per brain.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "brain/brain.h"
#include "brain/brain_spec.h"
#include "sim/task.h"

namespace copac::brain {

// Builds the brain `spec` describes (its healthy network found under spec.network_roots, then
// lesioned) acting in `task`'s action box. spec has been validated.
using BrainFactory = std::function<std::unique_ptr<Brain>(const BrainSpec& spec, const sim::TaskSpec& task)>;

// Validates `spec`, then builds brain `name`. Throws std::invalid_argument for an unknown name
// (listing the registered ones) and whatever the brain's factory throws (sim::ModelFileNotFound
// for a missing network, std::invalid_argument for a network that does not fit the task).
std::unique_ptr<Brain> MakeBrain(const std::string& name, const BrainSpec& spec, const sim::TaskSpec& task);

// The names MakeBrain knows: the built-in ones, then those added by RegisterBrain in order.
std::vector<std::string> BrainNames();

// Adds a brain of one's own (or a test's) under `name`; MakeBrain, BrainNames and every M-bar
// setup know it from then on. Throws std::invalid_argument for an empty name, a name already
// known or an empty factory. Not thread-safe: register at start-up.
void RegisterBrain(const std::string& name, BrainFactory factory);

}  // namespace copac::brain
