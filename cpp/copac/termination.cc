#include "copac/termination.h"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace copac {
namespace {

bool Never(const float*) { return false; }

bool DoublePendulumFell(const float* o) {
  const float s1 = o[1], s2 = o[2], c1 = o[3], c2 = o[4];
  const float y = 0.6f * c1 + 0.6f * (c1 * c2 - s1 * s2);
  return y <= 1.0f;
}

bool ElbowFar(const float* o) { return std::fabs(o[2]) > static_cast<float>(2.0 * M_PI); }

bool HandFar(const float* o) {
  float sum = 0.0f;
  for (int k = 0; k < 15; ++k) sum += o[61 + k] * o[61 + k];
  return std::sqrt(sum) > 0.22f;
}

bool LanderOffScreen(const float* o) { return std::fabs(o[0]) >= 1.0f; }

struct Rule {
  const char* task;
  int obs_dim;
  TerminationFn fn;
};

const std::vector<Rule>& Rules() {
  static const std::vector<Rule> rules = {
      {"Pendulum-v1", 3, Never},
      {"LunarLander-v2", 8, LanderOffScreen},
      {"Swimmer-v4", 8, Never},
      {"Reacher-v4", 11, Never},
      {"InvertedDoublePendulum-v4", 11, DoublePendulumFell},
      {"myoElbowPose1D6MRandom-v0", 9, ElbowFar},
      {"myoHandReachFixed-v0", 115, HandFar},
  };
  return rules;
}

}  // namespace

TerminationFn TerminationFor(const std::string& task_id, int obs_dim) {
  std::string known;
  for (const Rule& rule : Rules()) {
    if (task_id == rule.task) {
      if (obs_dim != rule.obs_dim) {
        throw std::invalid_argument("TerminationFor('" + task_id + "'): obs_dim should be " +
                                    std::to_string(rule.obs_dim) + ", got " + std::to_string(obs_dim));
      }
      return rule.fn;
    }
    known += (known.empty() ? "" : ", ") + std::string(rule.task);
  }
  throw std::invalid_argument("no termination rule for task '" + task_id + "' (known: " + known + ")");
}

}  // namespace copac
