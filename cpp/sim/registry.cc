#include "sim/registry.h"

#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <utility>

#include "base/named_registry.h"
#include "sim/tasks/gymnasium_mujoco.h"
#include "sim/tasks/myo_elbow_pose.h"
#include "sim/tasks/myo_hand_reach.h"
#include "sim/tasks/pendulum.h"

namespace copac::sim {
namespace {

// The built-in tasks, one line each; RegisterTask appends.
NamedRegistry<TaskFactory>& Factories() {
  static NamedRegistry<TaskFactory> factories(
      "task id", {
                     {"Pendulum-v1", [](const std::string&) { return std::make_unique<Pendulum>(); }},
                     {"Swimmer-v4", [](const std::string& root) { return MakeSwimmer(root + "/gymnasium"); }},
                     {"Reacher-v4", [](const std::string& root) { return MakeReacher(root + "/gymnasium"); }},
                     {"InvertedDoublePendulum-v4",
                      [](const std::string& root) { return MakeInvertedDoublePendulum(root + "/gymnasium"); }},
                     {"myoElbowPose1D6MRandom-v0",
                      [](const std::string& root) { return std::make_unique<MyoElbowPose>(root + "/myosuite"); }},
                     {"myoHandReachFixed-v0",
                      [](const std::string& root) { return std::make_unique<MyoHandReach>(root + "/myosuite"); }},
                 });
  return factories;
}

}  // namespace

std::unique_ptr<Task> MakeTask(const std::string& id, const std::string& model_root) {
  return Factories().Get(id)(model_root);
}

std::vector<std::string> TaskIds() { return Factories().Names(); }

void RegisterTask(const std::string& id, TaskFactory factory) {
  Factories().Add("RegisterTask", id, std::move(factory));
}

std::string DefaultModelRoot() {
  const char* root = std::getenv("COPAC_MODEL_ROOT");
  if (root && *root) return root;
  const char* home = std::getenv("HOME");
  return std::string(home ? home : ".") + "/.cache/copac/models";
}

}  // namespace copac::sim
