#include "brain/electrodes.h"

#include <cmath>
#include <random>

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

// The electrodes as this library built them before layouts were data (kept here verbatim as the
// reference the presets must reproduce bit for bit).
struct LegacyElectrodes {
  LegacyElectrodes(int n_units, ElectrodeSettings settings) : settings(settings) {
    weights.resize(n_units, settings.count);
    for (int k = 0; k < settings.count; ++k) {
      const double centre = (k + 1) * static_cast<double>(n_units) / (settings.count + 1);
      double total = 0.0;
      for (int i = 0; i < n_units; ++i) {
        const double z = (i - centre) / settings.sigma;
        const double w = std::exp(-0.5 * z * z);
        weights(i, k) = static_cast<float>(w);
        total += w;
      }
      weights.col(k) /= static_cast<float>(total);
    }
    buffer = Eigen::VectorXf::Zero(n_units);
    stim = Eigen::VectorXf::Zero(settings.count);
  }
  void Step(const double* c, Eigen::VectorXf& current) {
    for (int k = 0; k < settings.count; ++k) stim[k] = static_cast<float>(c[k]);
    buffer.noalias() += weights * stim;
    current = buffer;
    buffer *= static_cast<float>(1.0 - settings.decay);
  }
  ElectrodeSettings settings;
  nn::Matrix weights;
  Eigen::VectorXf buffer, stim;
};

TEST(ElectrodeLayout, PresetsReproduceTheLegacyElectrodesBitForBit) {
  for (const auto& settings : {ElectrodePreset("icml", 2), ElectrodePreset("icml", 5), ElectrodePreset("bryan", 16)}) {
    LegacyElectrodes legacy(100, settings);
    Electrodes e(EvenLayout(100, settings));
    ASSERT_TRUE(e.weights() == legacy.weights);
    EXPECT_EQ(e.layout().gain, 1.0);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-5, 5);
    std::vector<double> c(settings.count);
    Eigen::VectorXf a(100), b(100);
    for (int t = 0; t < 50; ++t) {
      for (double& x : c) x = u(rng);
      legacy.Step(c.data(), a);
      e.Step(c.data(), b);
      ASSERT_TRUE(a == b) << "step " << t;
    }
  }
}

TEST(ElectrodeLayout, GaussianUnitListAndWeightLayouts) {
  const ElectrodeLayout g = GaussianLayout(100, {10.0, 50.5}, 2.0, 1.0, 0.5);
  EXPECT_EQ(g.count(), 2);
  EXPECT_EQ(g.units(), 100);
  Eigen::Index peak;
  g.weights.col(0).maxCoeff(&peak);
  EXPECT_EQ(peak, 10);
  EXPECT_NEAR(g.weights(50, 1), g.weights(51, 1), 1e-7f);  // symmetric about 50.5
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(g.weights.col(k).sum(), 1.0f, 1e-5f);

  const ElectrodeLayout u = UnitListLayout(10, {{2}, {4, 5, 9}}, 1.0, 1.0);
  EXPECT_EQ(u.weights(2, 0), 1.0f);
  EXPECT_EQ(u.weights.col(0).sum(), 1.0f);
  EXPECT_FLOAT_EQ(u.weights(9, 1), 1.0f / 3.0f);
  EXPECT_EQ(u.weights(3, 1), 0.0f);

  nn::Matrix raw = nn::Matrix::Zero(4, 1);
  raw(1, 0) = 3.0f;
  raw(2, 0) = 1.0f;
  const ElectrodeLayout w = WeightLayout(raw, 1.0, 1.0);
  EXPECT_FLOAT_EQ(w.weights(1, 0), 0.75f);
  EXPECT_FLOAT_EQ(w.weights(2, 0), 0.25f);
}

TEST(ElectrodeLayout, GainScalesTheCurrentAndStepOnLeavesTheBufferAlone) {
  Electrodes one(UnitListLayout(5, {{1}, {3}}, 1.0, 0.5)), two(UnitListLayout(5, {{1}, {3}}, 2.0, 0.5));
  const double c[2] = {1.5, -1.0};
  Eigen::VectorXf a(5), b(5);
  one.Step(c, a);
  two.Step(c, b);
  EXPECT_EQ(a[1], 1.5f);
  EXPECT_EQ(b[1], 3.0f);
  EXPECT_EQ(b[3], -2.0f);
  // the decayed pulse is carried over: half of it remains
  EXPECT_EQ(one.buffer()[1], 0.75f);
  Eigen::VectorXf outside = one.buffer(), current(5);
  one.StepOn(c, outside, current);
  EXPECT_EQ(current[1], 0.75f + 1.5f);
  EXPECT_EQ(one.buffer()[1], 0.75f);  // its own buffer did not move
  EXPECT_EQ(outside[1], 0.5f * (0.75f + 1.5f));
}

TEST(ElectrodeLayout, RejectsBadLayouts) {
  EXPECT_THROW(GaussianLayout(100, {}, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianLayout(100, {120.0}, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianLayout(100, {std::nan("")}, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianLayout(100, {5.0}, 0.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianLayout(100, {5.0}, 1.0, 0.0, 1.0), std::invalid_argument);  // gain
  EXPECT_THROW(GaussianLayout(100, {5.0}, 1.0, 1.0, 1.5), std::invalid_argument);  // decay
  EXPECT_THROW(UnitListLayout(10, {{}}, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(UnitListLayout(10, {{10}}, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(UnitListLayout(10, {{3, 3}}, 1.0, 1.0), std::invalid_argument);
  nn::Matrix bad = nn::Matrix::Ones(4, 2);
  bad(0, 1) = -1.0f;
  EXPECT_THROW(WeightLayout(bad, 1.0, 1.0), std::invalid_argument);
  bad(0, 1) = std::nanf("");
  EXPECT_THROW(WeightLayout(bad, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(WeightLayout(nn::Matrix::Zero(4, 2), 1.0, 1.0), std::invalid_argument);
  ElectrodeLayout unnormalised{nn::Matrix::Ones(4, 1), 1.0, 1.0};
  EXPECT_THROW(Electrodes{unnormalised}, std::invalid_argument);
  try {
    WeightLayout(nn::Matrix::Ones(4, 1), 1.0, 2.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("decay"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace copac::brain
