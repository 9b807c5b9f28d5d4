// Gymnasium 0.29.1's MuJoCo tasks on MuJoCo 2.2: InvertedDoublePendulum-v4, Reacher-v4 and
// Swimmer-v4 (default weights). Each class lives in its own .cc, since nothing but the registry
// needs its type; these are the factories the registry calls. model_dir holds Gymnasium's MJCF
// (inverted_double_pendulum.xml, reacher.xml, swimmer.xml).
#pragma once

#include <memory>
#include <string>

#include "sim/task.h"

namespace copac::sim {

std::unique_ptr<Task> MakeInvertedDoublePendulum(const std::string& model_dir);
std::unique_ptr<Task> MakeReacher(const std::string& model_dir);
std::unique_ptr<Task> MakeSwimmer(const std::string& model_dir);

}  // namespace copac::sim
