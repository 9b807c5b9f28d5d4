// Each task's termination rule as a function of a (predicted) next observation, for model
// rollouts that have no simulator to ask (MBPO's termination functions). The rules are the ones
// the tasks apply in cpp/sim/tasks/*.cc, rewritten on the observation:
//   Pendulum-v1, Reacher-v4, Swimmer-v4: never (they only time out).
//   InvertedDoublePendulum-v4: the tip height y <= 1, where y = 0.6 cos q1 + 0.6 cos(q1 + q2)
//     (the model's pole lengths, the hinge at height 0), from obs[1..4] = sin q1, sin q2, cos q1, cos q2.
//   myoElbowPose1D6MRandom-v0: |target - q| > 2 pi, obs[2] being target - q.
//   myoHandReachFixed-v0: the norm of the 15 fingertip errors obs[61..76) > 0.22 (MyoSuite skips
//     it on the first step only, which a rollout from a stored state never is).
//   LunarLander-v2: |x| >= 1 (obs[0]); a crash or a landing depends on contacts the observation
//     does not show, so the model's episodes end only by leaving the screen.
#pragma once

#include <string>

namespace copac {

// true if the MDP ends at next_obs (obs_dim floats)
using TerminationFn = bool (*)(const float* next_obs);

// The rule for `task_id`, checked against the task's observation size. Throws
// std::invalid_argument for an unknown task (listing the known ones) or a size mismatch.
TerminationFn TerminationFor(const std::string& task_id, int obs_dim);

}  // namespace copac
