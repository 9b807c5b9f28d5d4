// Process-wide MuJoCo error and warning handlers.
//
// MuJoCo 2.2's default error handler prints, waits for a key and exits the process; the one
// installed here throws copac::sim::MujocoError instead, so a bad model or an internal error
// becomes an exception at the API boundary. Warnings are counted per mjData by MuJoCo itself
// (mjData.warning) and printed by nobody.
#pragma once

#include <stdexcept>
#include <string>

namespace copac::sim {

class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A model file that does not exist (Python: FileNotFoundError).
class ModelFileNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Idempotent and thread-safe; called by every MuJoCo task's constructor.
void InstallMujocoHandlers();

}  // namespace copac::sim
