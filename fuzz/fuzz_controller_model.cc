// The embedded controller's model-file loader (controller/model_file.h, LoadMlpFile: no exceptions,
// a status and a message) and Controller::Init from files. The first byte says what the rest is
// and where it goes:
//   byte % 4: 0 LoadMlpFile alone; 1, 2, 3 the f-hat, critic0 or critic1 file of Controller::Init,
//     the other two being the packaged Pendulum files (models/f_hat, models/world/Pendulum-v1);
//   byte / 4 % 4 == 3: the rest is the whole file; otherwise it is the payload, which the harness
//     wraps in a valid header and CRC-32 (a fuzzer would almost never match a checksum itself).
// The file is a memfd, opened by its /proc/self/fd path like any other file. Checked:
//   a refusal is kFileCorrupt (the file is always readable) with a message naming the file, and
//     leaves the network it was given unchanged;
//   an accepted network runs a forward pass, and whenever nn::Mlp's own loader accepts the same
//     file too, both hold the same widths, activations and parameters, bit for bit;
//   Init either succeeds and then decides inside the envelope (and returns the envelope's zero for
//     a non-finite observation), or fails with kFileCorrupt / kShapeMismatch, a message, and an
//     uninitialised controller.
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "controller/controller.h"
#include "controller/model_file.h"
#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "nn/mlp.h"

namespace {

using copac::controller::Status;

// One memfd for the whole run, rewritten for every input.
struct MemFile {
  MemFile() : fd(memfd_create("fuzz_controller_model", 0)), path("/proc/self/fd/" + std::to_string(fd)) {
    if (fd < 0) copac::fuzz::Fail("memfd_create failed");
  }
  void Write(const std::string& bytes) {
    if (ftruncate(fd, 0) != 0 || pwrite(fd, bytes.data(), bytes.size(), 0) != static_cast<ssize_t>(bytes.size())) {
      copac::fuzz::Fail("cannot write the memfd");
    }
  }
  int fd;
  std::string path;
};

std::string Wrapped(const std::string& payload) {
  std::string file = "COPACMLP";
  const uint32_t version = 1, crc = copac::nn::Crc32(payload.data(), payload.size());
  const uint64_t size = payload.size();
  file.append(reinterpret_cast<const char*>(&version), 4);
  file.append(reinterpret_cast<const char*>(&size), 8);
  file += payload;
  file.append(reinterpret_cast<const char*>(&crc), 4);
  return file;
}

// A small network that a refusal must leave as it was.
copac::controller::FixedMlp Sentinel() {
  copac::controller::FixedMlp net;
  net.Assign({{2, 1}, copac::controller::Act::kRelu, copac::controller::Act::kIdentity}, {0.5f, -0.25f, 0.125f});
  return net;
}

void CheckLoaded(const copac::controller::FixedMlp& net, const std::string& file, const std::string& path) {
  const copac::controller::FixedMlpShape& shape = net.shape();
  COPAC_FUZZ_REQUIRE(
      shape.sizes.size() >= 2 && static_cast<long long>(net.parameters().size()) == shape.ParameterCount(),
      "an accepted network's parameters do not fit its widths");
  copac::controller::FixedMlpPass pass;
  pass.Resize(net, 1, /*fixed_inputs=*/0, /*gradient=*/false);
  const copac::nn::Matrix input = copac::nn::Matrix::Constant(1, net.input_size(), 0.5f);
  const copac::nn::Matrix& y = pass.Forward(net, input);
  COPAC_FUZZ_REQUIRE(y.rows() == 1 && y.cols() == net.output_size(), "forward shape");
  // nn::Mlp's loader reads the same format: where it accepts, the two must agree exactly
  try {
    uint32_t version = 0;
    copac::nn::BinaryReader in(copac::nn::ParseChecksummedBytes(file, path, "COPACMLP", 1, &version), path);
    const copac::nn::Mlp reference = copac::nn::Mlp::Deserialize(in);
    in.ExpectEnd();
    const copac::nn::Vector& p = reference.parameters();
    COPAC_FUZZ_REQUIRE(reference.settings().sizes == shape.sizes &&
                           static_cast<int>(reference.settings().hidden) == static_cast<int>(shape.hidden) &&
                           static_cast<int>(reference.settings().output) == static_cast<int>(shape.output) &&
                           static_cast<size_t>(p.size()) == net.parameters().size() &&
                           std::memcmp(p.data(), net.parameters().data(), net.parameters().size() * sizeof(float)) == 0,
                       "the controller and nn::Mlp read the same file differently");
  } catch (const std::runtime_error&) {
    // nn::Mlp's bounds are not the controller's (docs/design.md): a refusal there is no finding
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static MemFile mem;
  static const std::string models = COPAC_MODELS_DIR;
  const int role = data[0] % 4;
  const bool whole_file = (data[0] / 4) % 4 == 3;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string file = whole_file ? rest : Wrapped(rest);
  mem.Write(file);

  if (role == 0) {
    copac::controller::FixedMlp net = Sentinel();
    std::string error;
    const Status status = copac::controller::LoadMlpFile(mem.path, &net, &error);
    if (status == Status::kOk) {
      CheckLoaded(net, file, mem.path);
      return 0;
    }
    COPAC_FUZZ_REQUIRE(status == Status::kFileCorrupt, std::string("a readable file refused as ") +
                                                           copac::controller::StatusName(status) + ": " + error);
    COPAC_FUZZ_REQUIRE(
        error.find("MLP file '" + mem.path + "'") != std::string::npos && error.size() > mem.path.size() + 20,
        "a refusal that does not name the file and the field: " + error);
    const copac::controller::FixedMlp sentinel = Sentinel();
    COPAC_FUZZ_REQUIRE(net.shape().sizes == sentinel.shape().sizes && net.parameters() == sentinel.parameters(),
                       "a refused file changed the network");
    return 0;
  }

  copac::controller::ControllerFiles files =
      copac::controller::WorldCriticFiles(models, "Pendulum-v1", models + "/f_hat/Pendulum-v1.mlp");
  std::string* fuzzed[3] = {&files.f_hat, &files.critic0, &files.critic1};
  *fuzzed[role - 1] = mem.path;
  copac::controller::ControllerSettings settings;  // stim_dim 2, as the packaged f-hat reads
  settings.search.screen = 16;                     // a small search: the files are under test, not the search
  settings.search.iterations = 4;
  settings.envelope = {5.0, 1.0, 40.0};
  copac::controller::Controller controller;
  std::string error;
  const Status status = controller.Init(settings, files, &error);
  if (status != Status::kOk) {
    COPAC_FUZZ_REQUIRE(status == Status::kFileCorrupt || status == Status::kShapeMismatch,
                       std::string("Init failed as ") + copac::controller::StatusName(status) + ": " + error);
    COPAC_FUZZ_REQUIRE(!error.empty() && !controller.ready(), "a failed Init without a message, or ready");
    return 0;
  }
  COPAC_FUZZ_REQUIRE(controller.ready() && controller.stim_dim() == 2,
                     "Init succeeded but the controller is not ready");
  std::vector<double> obs(controller.obs_dim(), 0.4), stim(controller.stim_dim());
  for (int t = 0; t < 2; ++t) {
    const Status s = controller.Step(obs.data(), stim.data());
    COPAC_FUZZ_REQUIRE(s == Status::kOk,
                       std::string("a step of a ready controller: ") + copac::controller::StatusName(s));
    for (double c : stim) {
      COPAC_FUZZ_REQUIRE(std::isfinite(c) && std::abs(c) <= settings.envelope.amplitude,
                         "a stimulation outside the envelope: " + std::to_string(c));
    }
  }
  obs[0] = std::numeric_limits<double>::quiet_NaN();
  COPAC_FUZZ_REQUIRE(controller.Step(obs.data(), stim.data()) == Status::kNonFiniteObservation,
                     "a non-finite observation was not reported");
  for (double c : stim) COPAC_FUZZ_REQUIRE(c == 0.0, "a non-finite observation let stimulation through");
  return 0;
}
