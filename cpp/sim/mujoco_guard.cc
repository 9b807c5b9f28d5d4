#include "sim/mujoco_guard.h"

#include <mutex>

#include <mujoco/mujoco.h>

namespace copac::sim {
namespace {

void ThrowOnError(const char* message) { throw MujocoError(std::string("MuJoCo error: ") + message); }

// warnings stay in mjData.warning, where MujocoTask reads them after each step
void IgnoreWarning(const char*) {}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = ThrowOnError;
    mju_user_warning = IgnoreWarning;
  });
}

}  // namespace copac::sim
