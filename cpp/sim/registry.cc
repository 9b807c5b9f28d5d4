#include "sim/registry.h"

#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <utility>

#include "sim/tasks/inverted_double_pendulum.h"
#include "sim/tasks/myo_elbow_pose.h"
#include "sim/tasks/myo_hand_reach.h"
#include "sim/tasks/pendulum.h"
#include "sim/tasks/reacher.h"
#include "sim/tasks/swimmer.h"

namespace copac::sim {
namespace {

// The built-in tasks, one line each; RegisterTask appends.
std::vector<std::pair<std::string, TaskFactory>>& Factories() {
  static std::vector<std::pair<std::string, TaskFactory>> factories = {
      {"Pendulum-v1", [](const std::string&) { return std::make_unique<Pendulum>(); }},
      {"Swimmer-v4", [](const std::string& root) { return std::make_unique<Swimmer>(root + "/gymnasium"); }},
      {"Reacher-v4", [](const std::string& root) { return std::make_unique<Reacher>(root + "/gymnasium"); }},
      {"InvertedDoublePendulum-v4",
       [](const std::string& root) { return std::make_unique<InvertedDoublePendulum>(root + "/gymnasium"); }},
      {"myoElbowPose1D6MRandom-v0",
       [](const std::string& root) { return std::make_unique<MyoElbowPose>(root + "/myosuite"); }},
      {"myoHandReachFixed-v0",
       [](const std::string& root) { return std::make_unique<MyoHandReach>(root + "/myosuite"); }},
  };
  return factories;
}

}  // namespace

std::unique_ptr<Task> MakeTask(const std::string& id, const std::string& model_root) {
  for (const auto& [name, factory] : Factories()) {
    if (name == id) return factory(model_root);
  }
  std::string known;
  for (const auto& [name, factory] : Factories()) known += (known.empty() ? "" : ", ") + name;
  throw std::invalid_argument("unknown task id '" + id + "' (known: " + known + ")");
}

std::vector<std::string> TaskIds() {
  std::vector<std::string> ids;
  for (const auto& [name, factory] : Factories()) ids.push_back(name);
  return ids;
}

void RegisterTask(const std::string& id, TaskFactory factory) {
  if (id.empty()) throw std::invalid_argument("RegisterTask: the task id is empty");
  if (!factory) throw std::invalid_argument("RegisterTask('" + id + "'): the factory is empty");
  for (const auto& [name, existing] : Factories()) {
    if (name == id) throw std::invalid_argument("RegisterTask: task id '" + id + "' is already registered");
  }
  Factories().emplace_back(id, std::move(factory));
}

std::string DefaultModelRoot() {
  const char* root = std::getenv("COPAC_MODEL_ROOT");
  if (root && *root) return root;
  const char* home = std::getenv("HOME");
  return std::string(home ? home : ".") + "/.cache/copac/models";
}

}  // namespace copac::sim
