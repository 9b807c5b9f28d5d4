#include "brain/electrodes.h"

#include <cmath>

#include <gtest/gtest.h>

namespace copac::brain {
namespace {

TEST(Electrodes, ColumnsSumToOne) {
  for (const auto& settings : {ElectrodePreset("icml", 2), ElectrodePreset("icml", 5), ElectrodePreset("bryan", 16)}) {
    Electrodes e(100, settings);
    for (int k = 0; k < settings.count; ++k) EXPECT_NEAR(e.weights().col(k).sum(), 1.0f, 1e-5);
  }
}

TEST(Electrodes, IcmlPresetWithTwoElectrodesDrivesUnits33And67) {
  Electrodes e(100, ElectrodePreset("icml", 2));
  Eigen::Index unit;
  EXPECT_GT(e.weights().col(0).maxCoeff(&unit), 0.99f);
  EXPECT_EQ(unit, 33);
  EXPECT_GT(e.weights().col(1).maxCoeff(&unit), 0.99f);
  EXPECT_EQ(unit, 67);
  // decay 1: a pulse acts in its own step only
  Eigen::VectorXf current(100);
  const double pulse[2] = {3.0, 0.0}, none[2] = {0.0, 0.0};
  e.Step(pulse, current);
  EXPECT_NEAR(current[33], 3.0f, 0.02f);
  e.Step(none, current);
  EXPECT_EQ(current.squaredNorm(), 0.0f);
}

TEST(Electrodes, BryanImpulseResponseDecaysAsPointSevenToTheK) {
  Electrodes e(100, ElectrodePreset("bryan", 16));
  Eigen::VectorXf current(100);
  double pulse[16] = {}, none[16] = {};
  pulse[7] = 1.0;
  e.Step(pulse, current);
  const Eigen::VectorXf first = current;
  EXPECT_GT(first.maxCoeff(), 0.0f);
  for (int k = 1; k < 8; ++k) {
    e.Step(none, current);
    EXPECT_TRUE(current.isApprox(first * static_cast<float>(std::pow(0.7, k)), 1e-5f)) << "step " << k;
  }
  e.Reset();
  e.Step(none, current);
  EXPECT_EQ(current.squaredNorm(), 0.0f);
}

TEST(Electrodes, RejectsBadSettings) {
  EXPECT_THROW(ElectrodePreset("bryan", 2), std::invalid_argument);
  EXPECT_THROW(ElectrodePreset("nope", 2), std::invalid_argument);
  EXPECT_THROW(Electrodes(100, ElectrodeSettings{0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Electrodes(100, ElectrodeSettings{2, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(Electrodes(3, ElectrodeSettings{5, 1.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace copac::brain
