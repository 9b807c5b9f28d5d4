// The shape of the tests' hand-written brains on Pendulum-v1: observation 3, torque in [-2, 2],
// two stimulation channels. A test brain derives from it and writes Reset and Act.
#pragma once

#include "brain/brain.h"

namespace copac::test {

class PendulumShapedBrain : public brain::Brain {
 public:
  PendulumShapedBrain() : Brain({-2.0}, {2.0}) {}
  int obs_dim() const override { return 3; }
  int act_dim() const override { return 1; }
  int stim_dim() const override { return 2; }
};

}  // namespace copac::test
