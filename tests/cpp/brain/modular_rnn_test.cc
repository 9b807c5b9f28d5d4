#include "brain/modular_rnn.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "brain/electrodes.h"
#include "brain/mrnn_brain.h"

namespace copac::brain {
namespace {

ModularRnnSettings Tiny() {
  ModularRnnSettings s;
  s.units_per_module = 5;
  s.inter_density = 0.4;
  s.head_hidden = {6};
  s.seed = 3;
  return s;
}

bool NoAipM1(const nn::Matrix& m, int n) {
  return m.block(0, 2 * n, n, n).squaredNorm() == 0.0f && m.block(2 * n, 0, n, n).squaredNorm() == 0.0f;
}

TEST(ModularRnn, TopologyFollowsMichaels) {
  ModularRnn rnn(9, 6, ModularRnnSettings{});
  const int n = 100;
  const nn::Matrix& t = rnn.topology();
  for (int m = 0; m < 3; ++m) EXPECT_EQ(t.block(m * n, m * n, n, n).sum(), n * n);
  EXPECT_EQ(t.block(n, 2 * n, n, n).sum(), 1000);  // AIP -> F5
  EXPECT_EQ(t.block(2 * n, n, n, n).sum(), 1000);  // F5 -> AIP
  EXPECT_EQ(t.block(0, n, n, n).sum(), 1000);      // F5 -> M1
  EXPECT_EQ(t.block(n, 0, n, n).sum(), 1000);      // M1 -> F5
  EXPECT_TRUE(NoAipM1(t, n));
  EXPECT_TRUE(NoAipM1(rnn.recurrent(), n));
  // input enters AIP only
  EXPECT_EQ(rnn.input_weights().topRows(2 * n).squaredNorm(), 0.0f);
  EXPECT_GT(rnn.input_weights().bottomRows(n).squaredNorm(), 0.0f);
}

// dL/dparameters of TrainSequences against central differences of the loss.
TEST(ModularRnn, BackpropagationThroughTimeMatchesFiniteDifferences) {
  ModularRnn rnn(3, 2, Tiny());
  const int batch = 2, steps = 4;
  std::mt19937_64 rng(1);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  nn::Matrix obs(batch, steps * 3), targets(batch, steps * 2);
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = normal(rng);
  for (Eigen::Index i = 0; i < targets.size(); ++i) targets.data()[i] = 0.5f * normal(rng);
  rnn.TrainSequences(obs, targets, steps, /*adam=*/false);
  const nn::Vector analytic = rnn.Gradients();
  nn::Vector params = rnn.Parameters();
  const float h = 1e-2f;
  // J and I entries outside the anatomy (topology, input routing) are constants, not parameters
  const int n = 15, j_size = n * n, i_size = n * 3;
  auto structural_zero = [&](Eigen::Index i) {
    if (i < j_size) return rnn.topology().data()[i] == 0.0f;
    if (i < j_size + i_size) return (i - j_size) / 3 < 10;  // rows of M1 and F5: no input
    return false;
  };
  int nonzero = 0, rnn_nonzero = 0;
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    if (structural_zero(i)) {
      EXPECT_EQ(analytic[i], 0.0f);
      continue;
    }
    const float saved = params[i];
    params[i] = saved + h;
    rnn.SetParameters(params);
    const double up = rnn.TrainSequences(obs, targets, steps, false);
    params[i] = saved - h;
    rnn.SetParameters(params);
    const double down = rnn.TrainSequences(obs, targets, steps, false);
    params[i] = saved;
    const double numeric = (up - down) / (2 * h);
    // masked entries have zero gradient both ways: the loss does not depend on them
    EXPECT_NEAR(analytic[i], numeric, 2e-4 + 3e-2 * std::abs(numeric)) << "parameter " << i;
    nonzero += analytic[i] != 0.0f;
    rnn_nonzero += analytic[i] != 0.0f && i < j_size + i_size + n;
  }
  rnn.SetParameters(params);
  EXPECT_GT(nonzero, 30);  // units that stay below zero pass no gradient
  EXPECT_GT(rnn_nonzero, 20);
}

// Full-size modules (the input needs AIP -> F5 -> M1 to reach the head), a small head.
TEST(ModularRnn, TrainingLearnsAndKeepsTheAnatomy) {
  ModularRnnSettings settings;
  settings.head_hidden = {64};
  settings.seed = 3;
  ModularRnn rnn(3, 2, settings);
  const int batch = 8, steps = 10;
  // each sequence holds one observation; the target is the sign of its first entry
  const nn::Matrix one = nn::Matrix::Random(batch, 3);
  nn::Matrix obs(batch, steps * 3), targets(batch, steps * 2);
  for (int t = 0; t < steps; ++t) {
    obs.middleCols(t * 3, 3) = one;
    for (int b = 0; b < batch; ++b) targets.block(b, t * 2, 1, 2).setConstant(one(b, 0) > 0 ? 0.5f : -0.5f);
  }
  const double first = rnn.TrainSequences(obs, targets, steps);
  double last = first;
  for (int i = 0; i < 300; ++i) last = rnn.TrainSequences(obs, targets, steps);
  EXPECT_LT(last, 0.5 * first);
  EXPECT_TRUE(NoAipM1(rnn.recurrent(), 100));
  EXPECT_TRUE((rnn.recurrent().array() * (1.0f - rnn.topology().array())).matrix().squaredNorm() == 0.0f);
}

TEST(ModularRnn, SilencedUnitsStaySilentUnderStimulation) {
  ModularRnn rnn(9, 6, ModularRnnSettings{});
  rnn.SilenceFraction(Module::kM1, 1.0, 5);
  MrnnBrain brain(rnn, std::vector<double>(6, -1.0), std::vector<double>(6, 1.0), ElectrodePreset("icml", 2));
  const double obs[9] = {0.1, 0.0, 0.2, 0, 0, 0, 0, 0, 0}, none[2] = {0, 0}, strong[2] = {5, -5};
  double a[6], b[6];
  brain.Reset(0);
  brain.Act(obs, none, a);
  EXPECT_EQ(brain.rates().head(100).squaredNorm(), 0.0f);
  brain.Reset(0);
  brain.Act(obs, strong, b);
  EXPECT_EQ(brain.rates().head(100).squaredNorm(), 0.0f);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(a[j], b[j]);
}

TEST(ModularRnn, StimulationMovesAHealthyBrain) {
  ModularRnn rnn(9, 6, ModularRnnSettings{});
  MrnnBrain brain(rnn, std::vector<double>(6, -1.0), std::vector<double>(6, 1.0), ElectrodePreset("icml", 2));
  const double obs[9] = {0.1, 0.0, 0.2, 0, 0, 0, 0, 0, 0}, none[2] = {0, 0}, strong[2] = {5, 5};
  double a[6], b[6];
  brain.Reset(0);
  brain.Act(obs, none, a);
  const float r33 = brain.rates()[33];
  brain.Reset(0);
  brain.Act(obs, strong, b);
  EXPECT_GT(brain.rates()[33], r33);  // the first stimulation of the episode acts
  double diff = 0;
  for (int j = 0; j < 6; ++j) diff += std::abs(a[j] - b[j]);
  EXPECT_GT(diff, 0.0);
}

TEST(ModularRnn, LesionKinds) {
  ModularRnn rnn(9, 6, ModularRnnSettings{});
  rnn.SilenceFraction(Module::kM1, 0.25, 1);
  EXPECT_EQ((rnn.unit_mask().head(100).array() == 0).count(), 25);
  rnn.SilenceRange(Module::kF5, 10, 20);
  EXPECT_EQ((rnn.unit_mask().segment(100, 100).array() == 0).count(), 10);
  EXPECT_THROW(rnn.SilenceRange(Module::kF5, 90, 120), std::invalid_argument);
  EXPECT_THROW(rnn.SilenceFraction(Module::kM1, 2.0, 1), std::invalid_argument);
  rnn.LesionBlock(Module::kAip, Module::kF5, 0.5, 2);
  EXPECT_EQ(rnn.connection_mask().block(100, 200, 100, 100).sum(), 500);
  rnn.CutF5M1();
  EXPECT_EQ(rnn.connection_mask().block(0, 100, 100, 100).sum(), 0);
  EXPECT_EQ(rnn.connection_mask().block(100, 0, 100, 100).sum(), 0);
  EXPECT_EQ(rnn.topology().block(0, 100, 100, 100).sum(), 1000);  // the anatomy is remembered
}

TEST(ModularRnn, SaveLoadRoundTrip) {
  ModularRnn rnn(3, 2, Tiny());
  rnn.SilenceFraction(Module::kM1, 0.4, 2);
  const std::string path = ::testing::TempDir() + "/mrnn_roundtrip.bin";
  rnn.Save(path);
  const ModularRnn loaded = ModularRnn::Load(path);
  EXPECT_TRUE(loaded.Parameters() == rnn.Parameters());
  EXPECT_TRUE(loaded.unit_mask() == rnn.unit_mask());
  EXPECT_TRUE(loaded.connection_mask() == rnn.connection_mask());
  std::remove(path.c_str());
}

TEST(ModularRnn, AHeadLargerThanTheFileIsRefusedBeforeAllocating) {
  // a valid recurrent part of 15 units, then a header that claims a head of six 4096-wide layers
  // (84 million parameters) which the payload does not hold: refused from the sizes alone, not
  // after allocating and initialising 1 GB of head and Adam moments (found by a crafted
  // fuzz_modular_rnn input: a minute and 1.6 GB under ASan before the refusal)
  nn::BinaryWriter out;
  out.WriteI32(3);    // obs_dim
  out.WriteI32(2);    // act_dim
  out.WriteI32(5);    // units_per_module
  out.WriteF64(0.1);  // alpha
  out.WriteF64(0.4);  // inter_density
  out.WriteI32(0);    // input module
  out.WriteU32(6);
  for (int i = 0; i < 6; ++i) out.WriteI32(4096);
  out.WriteU64(0);  // seed
  const int units = 15, floats = 2 * units * units + (units * units + units * 3 + units) + 2 * units;
  const std::vector<float> zeros(floats, 0.0f);  // no connections, zero weights: a valid recurrent part
  out.WriteFloats(zeros.data(), zeros.size());
  nn::BinaryReader in(out.bytes(), "modular RNN file 'big_head.rnn'");
  try {
    ModularRnn::Deserialize(in);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated: a modular RNN of 15 units and a head of 83939330 parameters"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace copac::brain
