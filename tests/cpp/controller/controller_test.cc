#include "controller/controller.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controller/model_file.h"
#include "copac/copac_agent.h"
#include "copac/stim_objective.h"
#include "controller/fixed_objective.h"
#include "nn/binary_io.h"
#include "nn/mlp.h"
#include "support/alloc_counter.h"
#include "support/file_bytes.h"

namespace copac::controller {
namespace {

const std::string kModels = COPAC_MODELS_DIR;

std::string FHatFile(const std::string& task) { return kModels + "/f_hat/" + task + ".mlp"; }
std::string CriticFile(const std::string& task, int i) {
  return kModels + "/world/" + task + "/critic" + std::to_string(i) + ".mlp";
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("copac_controller_test_" + name)).string();
}

FixedMlp ToFixed(const nn::Mlp& mlp) {
  FixedMlpShape shape;
  shape.sizes = mlp.settings().sizes;
  shape.hidden = static_cast<Act>(mlp.settings().hidden);
  shape.output = static_cast<Act>(mlp.settings().output);
  const nn::Vector& p = mlp.parameters();
  FixedMlp net;
  net.Assign(shape, std::vector<float>(p.data(), p.data() + p.size()));
  return net;
}

// Observations spread like a task's (unit scale), from a fixed seed.
std::vector<std::vector<double>> Observations(int obs_dim, int count, double scale, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<std::vector<double>> out(count, std::vector<double>(obs_dim));
  for (auto& o : out) {
    for (double& v : o) v = u(rng);
  }
  return out;
}

// A payload in nn::Mlp's file layout with the given fields, wrapped and checksummed.
void WriteMlpFile(const std::string& path, const std::vector<int32_t>& sizes, int32_t hidden, int32_t output,
                  uint64_t stored_count, const std::vector<float>& params) {
  nn::BinaryWriter w;
  w.WriteU32(static_cast<uint32_t>(sizes.size()));
  for (int32_t s : sizes) w.WriteI32(s);
  w.WriteI32(hidden);
  w.WriteI32(output);
  w.WriteU64(stored_count);
  w.WriteFloats(params.data(), params.size());
  nn::WriteChecksummedFile(path, "COPACMLP", 1, w.bytes());
}

TEST(ModelFile, ReadsPackagedCriticsExactly) {
  for (const std::string task : {"Pendulum-v1", "myoHandReachFixed-v0"}) {
    const nn::Mlp reference = nn::Mlp::Load(CriticFile(task, 0));
    FixedMlp net;
    std::string error;
    ASSERT_EQ(LoadMlpFile(CriticFile(task, 0), &net, &error), Status::kOk) << error;
    EXPECT_EQ(net.shape().sizes, reference.settings().sizes);
    ASSERT_EQ(net.parameters().size(), static_cast<size_t>(reference.parameters().size()));
    for (size_t i = 0; i < net.parameters().size(); ++i) ASSERT_EQ(net.parameters()[i], reference.parameters()[i]);
  }
}

TEST(ModelFile, RejectsUntrustedFilesWithTheFileAndField) {
  FixedMlp net;
  std::string error;
  EXPECT_EQ(LoadMlpFile(TempPath("absent.mlp"), &net, &error), Status::kFileUnreadable);
  EXPECT_NE(error.find("absent.mlp"), std::string::npos) << error;
  EXPECT_EQ(LoadMlpFile(std::filesystem::temp_directory_path().string(), &net, &error), Status::kFileUnreadable)
      << error;

  const std::string good = test::ReadFileBytes(CriticFile("Pendulum-v1", 0));
  const std::string path = TempPath("bad.mlp");
  auto expect_corrupt = [&](const std::string& bytes, const std::string& field) {
    test::WriteFileBytes(path, bytes);
    std::string why;
    EXPECT_EQ(LoadMlpFile(path, &net, &why), Status::kFileCorrupt) << field;
    EXPECT_NE(why.find(path), std::string::npos) << why;
    EXPECT_NE(why.find(field), std::string::npos) << "expected '" << field << "' in: " << why;
  };
  expect_corrupt(good.substr(0, good.size() - 9), "payload size");  // truncated
  expect_corrupt(good + "x", "payload size");                       // padded
  expect_corrupt(good.substr(0, 10), "file size");                  // shorter than a header
  std::string bytes = good;
  bytes[0] = 'X';
  expect_corrupt(bytes, "magic");
  bytes = good;
  bytes[8] = 7;
  expect_corrupt(bytes, "version");
  bytes = good;
  bytes[good.size() / 2] ^= 0x40;
  expect_corrupt(bytes, "checksum");

  // well-formed, checksummed files whose contents lie
  WriteMlpFile(path, {4, 1 << 20, 1}, 1, 0, 0, {});
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("sizes[1]"), std::string::npos) << error;
  WriteMlpFile(path, {4, 40000, 40000, 1}, 1, 0, 0, {});  // widths fine, 1.6e9 parameters
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("parameters"), std::string::npos) << error;
  WriteMlpFile(path, {2, 1}, 9, 0, 3, {0, 0, 0});
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("hidden activation"), std::string::npos) << error;
  WriteMlpFile(path, {2, 1}, 1, 0, 1000000, {0, 0, 0});  // a count that would allocate 4 MB
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("parameter count"), std::string::npos) << error;
  WriteMlpFile(path, {2, 1}, 1, 0, 3, {0, 0});  // fewer floats than stated
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("parameters"), std::string::npos) << error;
  WriteMlpFile(path, {2, 1}, 1, 0, 3, {0, NAN, 0});
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kFileCorrupt);
  EXPECT_NE(error.find("parameters[1]"), std::string::npos) << error;
  WriteMlpFile(path, {2, 1}, 1, 0, 3, {1, 2, 3});
  EXPECT_EQ(LoadMlpFile(path, &net, &error), Status::kOk) << error;
  std::remove(path.c_str());
}

TEST(Controller, ChecksSettingsAndShapes) {
  Controller c;
  std::string error;
  ControllerSettings s;
  s.search.starts = 0;
  EXPECT_EQ(c.Init(s, WorldCriticFiles(kModels, "Pendulum-v1", FHatFile("Pendulum-v1")), &error), Status::kBadSettings);
  EXPECT_NE(error.find("search.starts"), std::string::npos) << error;
  s = ControllerSettings();
  s.envelope.amplitude = -1;
  EXPECT_EQ(c.Init(s, WorldCriticFiles(kModels, "Pendulum-v1", FHatFile("Pendulum-v1")), &error), Status::kBadSettings);
  EXPECT_NE(error.find("envelope.amplitude"), std::string::npos) << error;
  s = ControllerSettings();
  s.stim_dim = 3;  // the packaged f-hat reads 3 + 2 inputs
  EXPECT_EQ(c.Init(s, WorldCriticFiles(kModels, "Pendulum-v1", FHatFile("Pendulum-v1")), &error),
            Status::kShapeMismatch);
  EXPECT_NE(error.find("f-hat"), std::string::npos) << error;
  // Pendulum's f-hat with the hand's critics
  EXPECT_EQ(
      c.Init(ControllerSettings(), WorldCriticFiles(kModels, "myoHandReachFixed-v0", FHatFile("Pendulum-v1")), &error),
      Status::kShapeMismatch);
  EXPECT_FALSE(c.ready());
  double obs[3] = {1, 0, 0}, stim[2] = {7, 7};
  EXPECT_EQ(c.Step(obs, stim), Status::kNotInitialised);
  EXPECT_EQ(stim[0], 0.0);
  EXPECT_EQ(stim[1], 0.0);
}

// The objective the controller maximises is the agent's, within float rounding (Eigen here,
// OpenBLAS there): values and gradients of copac::StimObjective on the same candidates.
void ExpectSameObjective(const std::string& task, double scale) {
  const nn::Mlp q1 = nn::Mlp::Load(CriticFile(task, 0)), q2 = nn::Mlp::Load(CriticFile(task, 1));
  const nn::Mlp f_hat = nn::Mlp::Load(FHatFile(task));
  const int obs_dim = q1.input_size() - f_hat.output_size(), rows = 64;
  StimObjective reference(obs_dim, 2, rows);
  FixedMlp nets[3] = {ToFixed(f_hat), ToFixed(q1), ToFixed(q2)};
  FixedObjective objective;
  objective.Resize(&nets[0], &nets[1], &nets[2], obs_dim, 2, rows, true);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  nn::Matrix c(rows, 2);
  for (const auto& obs : Observations(obs_dim, 5, scale, 9)) {
    for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = u(rng);
    reference.SetState(obs.data(), f_hat);
    reference.Evaluate(c, f_hat, q1, q2, true);
    objective.SetState(obs.data());
    objective.Evaluate(c, true);
    for (int i = 0; i < rows; ++i) {
      const float v = reference.value()[i];
      ASSERT_NEAR(objective.value()[i], v, 1e-5f * (1 + std::abs(v))) << task << " row " << i;
      for (int k = 0; k < 2; ++k) {
        const float g = reference.gradient()(i, k);
        ASSERT_NEAR(objective.gradient()(i, k), g, 1e-4f * (1 + std::abs(g))) << task << " row " << i;
      }
    }
  }
}

TEST(FixedObjective, EqualsTheAgentsObjectiveOnPendulum) { ExpectSameObjective("Pendulum-v1", 1.0); }
TEST(FixedObjective, EqualsTheAgentsObjectiveOnTheHand) { ExpectSameObjective("myoHandReachFixed-v0", 0.5); }

// The controller decides what the agent decides: CopacAgent::Act (the training-side gradient
// search through nn::Mlp and OpenBLAS) with the same f-hat and critics. Where the objective has
// a ridge (f-hat's tanh saturating: many stimulations give the same world action), float
// rounding can send the two searches to different points of it; there the decisions are equal
// in objective, which is what the test holds both to. It also counts exact agreements.
void ExpectMatchesAgent(const std::string& task, int count, double scale) {
  Controller controller;
  std::string error;
  ASSERT_EQ(controller.Init(ControllerSettings(), WorldCriticFiles(kModels, task, FHatFile(task)), &error), Status::kOk)
      << error;
  const nn::Mlp q1 = nn::Mlp::Load(CriticFile(task, 0)), q2 = nn::Mlp::Load(CriticFile(task, 1));
  const nn::Mlp f_hat = nn::Mlp::Load(FHatFile(task));
  sim::TaskSpec spec;
  spec.id = task;
  spec.obs_dim = controller.obs_dim();
  spec.act_dim = controller.act_dim();
  spec.act_low.assign(spec.act_dim, -1.0);
  spec.act_high.assign(spec.act_dim, 1.0);
  CopacSettings settings;  // the defaults: gradient search
  settings.q_update = false;
  CopacAgent agent(spec, 2, q1, q2, nullptr, safety::EnvelopeSettings{}, settings, 0);
  agent.brain_model().net().SetParameters(f_hat.parameters());
  StimObjective reference(controller.obs_dim(), 2, 1);

  int same = 0;
  std::vector<double> want(2), got(2);
  for (const auto& obs : Observations(controller.obs_dim(), count, scale, 7)) {
    agent.Act(obs.data(), false, want.data());
    StepReport report;
    ASSERT_EQ(controller.Step(obs.data(), got.data(), &report), Status::kOk);
    same += std::abs(want[0] - got[0]) < 1e-3 && std::abs(want[1] - got[1]) < 1e-3;
    // both decisions under the agent's own objective
    reference.SetState(obs.data(), f_hat);
    nn::Matrix c(1, 2);
    c << static_cast<float>(want[0]), static_cast<float>(want[1]);
    reference.Evaluate(c, f_hat, q1, q2, false);
    const float j_agent = reference.value()[0];
    c << static_cast<float>(got[0]), static_cast<float>(got[1]);
    reference.Evaluate(c, f_hat, q1, q2, false);
    const float j_controller = reference.value()[0];
    const float tol = 1e-4f * (1 + std::abs(j_agent));
    EXPECT_NEAR(j_controller, j_agent, tol)
        << task << ": agent (" << want[0] << ", " << want[1] << ") controller (" << got[0] << ", " << got[1] << ")";
    EXPECT_NEAR(report.value, j_controller, tol) << task << ": the controller's own value";
    float own = 0;
    ASSERT_EQ(controller.Objective(obs.data(), got.data(), &own), Status::kOk);
    EXPECT_NEAR(own, j_controller, tol);
  }
  std::printf("%s: %d of %d decisions equal the agent's within 1e-3, all within objective tolerance\n", task.c_str(),
              same, count);
  EXPECT_GT(same, 0) << task;
}

TEST(Controller, MatchesTheAgentsArgmaxOnPendulum) { ExpectMatchesAgent("Pendulum-v1", 100, 1.0); }
TEST(Controller, MatchesTheAgentsArgmaxOnTheHand) { ExpectMatchesAgent("myoHandReachFixed-v0", 20, 0.5); }

TEST(Controller, StepAllocatesNothingAndStaysInTheEnvelope) {
  ControllerSettings s;
  s.envelope.max_slew = 0.25;
  Controller c;
  std::string error;
  ASSERT_EQ(c.Init(s, WorldCriticFiles(kModels, "Pendulum-v1", FHatFile("Pendulum-v1")), &error), Status::kOk) << error;
  const auto observations = Observations(3, 50, 1.0, 3);
  std::vector<double> stim(2), previous(2, 0.0);
  size_t allocations = 0;
  {
    testing::AllocationCounter counter;
    for (const auto& obs : observations) {
      c.Step(obs.data(), stim.data());
      for (int k = 0; k < 2; ++k) {
        ASSERT_LE(std::abs(stim[k] - previous[k]), 0.25 + 1e-12);
        ASSERT_LE(std::abs(stim[k]), 5.0);
      }
      previous = stim;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  double bad[3] = {1, NAN, 0};
  EXPECT_EQ(c.Step(bad, stim.data()), Status::kNonFiniteObservation);
  EXPECT_EQ(stim[0], 0.0);
  EXPECT_EQ(stim[1], 0.0);
  EXPECT_GT(c.parameter_bytes(), 0u);
  EXPECT_GT(c.buffer_bytes(), 0u);
}

TEST(Controller, RehearsalChangesNoDecision) {
  // a loop that rehearses before each sample must stimulate exactly as one that does not: the
  // rehearsal's search leaves the envelope (slew and charge state) alone and allocates nothing
  ControllerSettings s;
  s.envelope.max_slew = 0.25;
  s.envelope.charge_budget = 20.0;
  const ControllerFiles files = WorldCriticFiles(kModels, "Pendulum-v1", FHatFile("Pendulum-v1"));
  Controller plain, rehearsing;
  std::string error;
  ASSERT_EQ(plain.Init(s, files, &error), Status::kOk) << error;
  ASSERT_EQ(rehearsing.Init(s, files, &error), Status::kOk) << error;
  const auto observations = Observations(3, 60, 1.0, 5);
  std::vector<double> a(2), b(2);
  size_t allocations = 0;
  {
    testing::AllocationCounter counter;
    for (size_t t = 0; t < observations.size(); ++t) {
      // rehearse at the last observation, as the firmware loop does, and at an unrelated one
      ASSERT_EQ(rehearsing.Rehearse(observations[t > 0 ? t - 1 : 0].data()), Status::kOk);
      ASSERT_EQ(rehearsing.Rehearse(observations[(t * 7) % observations.size()].data()), Status::kOk);
      plain.Step(observations[t].data(), a.data());
      rehearsing.Step(observations[t].data(), b.data());
      ASSERT_EQ(a, b) << "decision " << t;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  double bad[3] = {1, NAN, 0};
  EXPECT_EQ(rehearsing.Rehearse(bad), Status::kNonFiniteObservation);
  EXPECT_EQ(Controller().Rehearse(observations[0].data()), Status::kNotInitialised);
}

TEST(BrainModel, SavesAFileTheControllerLoads) {
  BrainModel model(3, 2, {-2.0}, {2.0}, BrainModelSettings{}, 11);
  const std::string path = TempPath("f_hat.mlp");
  model.Save(path);
  FixedMlp net;
  std::string error;
  ASSERT_EQ(LoadMlpFile(path, &net, &error), Status::kOk) << error;
  EXPECT_EQ(net.shape().sizes, (std::vector<int>{5, 64, 32, 8, 1}));
  EXPECT_EQ(net.shape().output, Act::kTanh);
  for (size_t i = 0; i < net.parameters().size(); ++i) ASSERT_EQ(net.parameters()[i], model.net().parameters()[i]);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace copac::controller
