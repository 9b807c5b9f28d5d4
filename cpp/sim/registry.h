// Task registry: creates a C++ task from its Gymnasium / MyoSuite id.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/task.h"

namespace copac::sim {

// model_root holds the third-party model files laid out as
//   <model_root>/gymnasium/*.xml            (Gymnasium's MuJoCo assets)
//   <model_root>/myosuite/...               (MyoSuite's envs/myo/assets and simhive/myo_sim)
// Throws std::invalid_argument for an unknown id (listing the known ones), and
// ModelFileNotFound / MujocoError if the model cannot be loaded.
std::unique_ptr<Task> MakeTask(const std::string& id, const std::string& model_root);

// The ids MakeTask knows: the built-in ones in the order of docs/spec.md §2, then those added by
// RegisterTask in the order they were added.
std::vector<std::string> TaskIds();

// Builds a task from the model root (a task without model files ignores it).
using TaskFactory = std::function<std::unique_ptr<Task>(const std::string& model_root)>;

// Adds a task of one's own (or a test's) under `id`; MakeTask and TaskIds know it from then on.
// Throws std::invalid_argument for an empty id, an id already known or an empty factory. Not
// thread-safe: register at start-up, before tasks are built on other threads.
void RegisterTask(const std::string& id, TaskFactory factory);

// COPAC_MODEL_ROOT if set and not empty, else $HOME/.cache/copac/models (where `python -m copac_cpp.assets`
// installs them); for C++ programs that have no Python to ask.
std::string DefaultModelRoot();

}  // namespace copac::sim
