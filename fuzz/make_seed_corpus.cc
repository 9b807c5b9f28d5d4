// Writes the fuzzers' seed corpus into <out>/<target>/: the payloads of the packaged model files
// (models/world/*/*.mlp, models/mrnn/*.rnn), a small Pendulum SAC run saved as a checkpoint (with
// and without its replay buffer), every task's saved state mid-episode, Adam states, brain states
// of the packaged modular RNN, envelope inputs, the four checkpointable stimulation policies and
// both M-bars of fuzz/policy_setups.h saved after real episodes, and the controller's model files
// (the packaged f-hat and critics, and an f-hat a CopAC run saved). Seeds are payloads (what follows a file's
// header), since a fuzzer that had to match a CRC-32 would never get past it; the container
// itself has its own target (fuzz_checksummed_file), seeded with the whole files.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "brain/modular_rnn.h"
#include "copac/online_protocol.h"
#include "copac/policy_checkpoint.h"
#include "brain/mrnn_brain.h"
#include "nn/adam.h"
#include "nn/binary_io.h"
#include "rl/sac_trainer.h"
#include "policy_setups.h"
#include "sim/registry.h"

namespace fs = std::filesystem;
using copac::nn::BinaryWriter;

namespace {

std::string ReadAll(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

void Write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string Payload(const fs::path& file, const char (&magic)[9]) {
  uint32_t version = 0;
  return copac::nn::ParseChecksummedBytes(ReadAll(file), file.string(), magic, 1, &version);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seed_corpus <output dir>\n";
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path models = COPAC_MODELS_DIR;
  int count = 0;
  auto put = [&](const char* target, const std::string& name, const std::string& bytes) {
    Write(out / target, name, bytes);
    ++count;
  };

  // packaged networks: payloads for the loaders, whole files for the container
  for (const auto& task_dir : fs::directory_iterator(models / "world")) {
    for (const auto& file : fs::directory_iterator(task_dir.path())) {
      if (file.path().extension() != ".mlp") continue;
      const std::string name = task_dir.path().filename().string() + "_" + file.path().stem().string();
      put("fuzz_mlp", name, Payload(file.path(), "COPACMLP"));
      put("fuzz_checksummed_file", name, std::string(1, '\0') + ReadAll(file.path()));
    }
  }
  for (const auto& file : fs::directory_iterator(models / "mrnn")) {
    const std::string name = file.path().stem().string();
    put("fuzz_modular_rnn", name, Payload(file.path(), "COPACRNN"));
    put("fuzz_checksummed_file", name, std::string(1, '\1') + ReadAll(file.path()));
  }

  // small networks as well: a fuzzer mutates a few kilobytes far faster than the packaged
  // networks' hundreds, and the long runs cap the input size (docs/usage.md)
  {
    copac::nn::Mlp mlp(
        copac::nn::StackedMlp(4, {16, 16}, 2, copac::nn::Activation::kRelu, copac::nn::Activation::kTanh));
    BinaryWriter w;
    mlp.Serialize(w);
    put("fuzz_mlp", "small_4_16_16_2", w.bytes());
    const fs::path file = fs::temp_directory_path() / ("copac_seed_small_" + std::to_string(::getpid()) + ".mlp");
    mlp.Save(file.string());
    put("fuzz_checksummed_file", "small_mlp", std::string(1, '\0') + ReadAll(file));
    fs::remove(file);
    copac::brain::ModularRnnSettings rs;
    rs.units_per_module = 6;
    rs.head_hidden = {8};
    copac::brain::ModularRnn rnn(3, 2, rs);
    rnn.SilenceFraction(copac::brain::Module::kM1, 0.5, 1);
    BinaryWriter rw;
    rnn.Serialize(rw);
    put("fuzz_modular_rnn", "small_6_units", rw.bytes());
  }

  // a small SAC run on Pendulum, saved mid-episode, with and without its replay buffer
  const fs::path tmp = fs::temp_directory_path() / ("copac_seed_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  {
    copac::rl::SacSettings s;
    s.hidden = {8, 8};
    s.buffer_size = 64;
    s.learning_starts = 16;
    s.batch_size = 8;
    s.seed = 3;
    copac::rl::SacTrainer trainer(copac::sim::MakeTask("Pendulum-v1", copac::sim::DefaultModelRoot()), s);
    trainer.Run(40);
    for (bool with_buffer : {false, true}) {
      const fs::path file = tmp / (with_buffer ? "buffer.sac" : "plain.sac");
      trainer.Save(file.string(), with_buffer);
      const std::string name = with_buffer ? "pendulum_with_buffer" : "pendulum";
      put("fuzz_sac_checkpoint", name, Payload(file, "COPACSAC"));
      put("fuzz_checksummed_file", name, std::string(1, '\2') + ReadAll(file));
    }
    // the Adam states inside it: a fresh one and one after steps, for 1 + byte % 64 parameters
    for (int n : {1, 5, 64}) {
      copac::nn::Adam adam(copac::nn::AdamSettings{}, n);
      copac::nn::Vector p = copac::nn::Vector::Constant(n, 0.3f), g = copac::nn::Vector::LinSpaced(n, -1.0f, 1.0f);
      for (int t = 0; t < 3; ++t) adam.Step(p, g);
      BinaryWriter w;
      adam.Serialize(w);
      put("fuzz_adam", "adam_" + std::to_string(n), std::string(1, static_cast<char>(n - 1)) + w.bytes());
    }
  }
  fs::remove_all(tmp);

  // every task's state a few steps into an episode (the first byte picks the task, in TaskIds order)
  const std::vector<std::string> ids = copac::sim::TaskIds();
  for (size_t i = 0; i < ids.size(); ++i) {
    auto task = copac::sim::MakeTask(ids[i], copac::sim::DefaultModelRoot());
    copac::sim::Vec obs(task->spec().obs_dim);
    task->Reset(7, obs);
    const copac::sim::Vec action = copac::sim::Vec::Constant(task->spec().act_dim, 0.1);
    for (int t = 0; t < 5; ++t) task->Step(action, obs);
    BinaryWriter w;
    task->SaveState(w);
    put("fuzz_task_state", ids[i], std::string(1, static_cast<char>(i)) + w.bytes());
  }

  // brain states of the packaged myoElbow modular RNN: at reset and after some stimulated steps
  {
    const copac::brain::ModularRnn rnn =
        copac::brain::ModularRnn::Load((models / "mrnn/myoElbowPose1D6MRandom-v0.rnn").string());
    copac::brain::MrnnBrain brain(rnn, std::vector<double>(rnn.act_dim(), 0.0), std::vector<double>(rnn.act_dim(), 1.0),
                                  copac::brain::ElectrodePreset("icml", 2));
    brain.Reset(0);
    std::vector<double> obs(brain.obs_dim(), 0.2), stim(brain.stim_dim(), 1.5), action(brain.act_dim());
    std::vector<double> state(brain.state_size());
    for (int t = 0; t <= 10; t += 5) {
      brain.SaveState(state.data());
      std::string bytes(reinterpret_cast<const char*>(state.data()), state.size() * sizeof(double));
      bytes.append(reinterpret_cast<const char*>(obs.data()), obs.size() * sizeof(double));
      bytes.append(reinterpret_cast<const char*>(stim.data()), stim.size() * sizeof(double));
      put("fuzz_brain_state", "step" + std::to_string(t), bytes);
      for (int k = 0; k < 5; ++k) brain.Act(obs.data(), stim.data(), action.data());
    }
  }

  // the envelope's input is a byte stream of settings and operations: a few plain seeds
  for (int i = 0; i < 4; ++i) {
    std::string bytes;
    for (int k = 0; k < 64 * (i + 1); ++k) bytes.push_back(static_cast<char>((k * 37 + i * 11) & 0xFF));
    put("fuzz_envelope", "bytes" + std::to_string(i), bytes);
  }
  // every checkpointable policy after one and after three real training episodes on M-bar (the
  // MLP brain), saved to a file the way a run does; the first byte picks the policy
  {
    const fs::path dir = fs::temp_directory_path() / ("copac_seed_pol_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    for (int kind = 0; kind < copac::fuzz::kPolicyKinds; ++kind) {
      auto policy = copac::fuzz::MakePolicy(kind);
      auto mdp = copac::fuzz::MakeMbar(0);
      for (int episode = 1; episode <= 3; ++episode) {
        copac::RunEpisode(*mdp, *policy, 20 + episode, /*training=*/true);
        if (episode == 2) continue;
        const std::string name = std::string(copac::fuzz::PolicyKindName(kind)) + "_episode" + std::to_string(episode);
        const fs::path file = dir / (name + ".pol");
        copac::SavePolicyState(*policy, file.string());
        put("fuzz_policy_state", name, std::string(1, static_cast<char>(kind)) + Payload(file, "COPACPOL"));
      }
      if (kind == 0) {
        // the f-hat this run fitted, as the controller would load it (role 1: Init's f-hat)
        const fs::path file = dir / "f_hat.mlp";
        static_cast<copac::CopacAgent&>(*policy).brain_model().Save(file.string());
        put("fuzz_controller_model", "copac_run_f_hat", std::string(1, '\1') + Payload(file, "COPACMLP"));
      }
    }
    fs::remove_all(dir);
  }

  // both M-bars: after a reset, mid-episode with the envelope limiting, and after the episode ended
  for (int kind = 0; kind < copac::fuzz::kMbarKinds; ++kind) {
    auto mdp = copac::fuzz::MakeMbar(kind);
    copac::sim::Vec obs(mdp->task().spec().obs_dim), action(mdp->task().spec().act_dim);
    copac::sim::Vec stim(mdp->stim_dim()), applied(mdp->stim_dim());
    mdp->Reset(9, obs);
    for (int t = 0; t <= copac::fuzz::kEpisodeSteps; ++t) {
      if (t == 0 || t == 4 || t == copac::fuzz::kEpisodeSteps) {
        BinaryWriter w;
        mdp->SaveState(w);
        put("fuzz_mbar_state", "mbar" + std::to_string(kind) + "_step" + std::to_string(t),
            std::string(1, static_cast<char>(kind)) + w.bytes());
      }
      if (t == copac::fuzz::kEpisodeSteps) break;
      stim.setConstant(t % 2 ? 4.0 : -4.0);  // slewing: the envelope changes most of them
      mdp->Step(stim, obs, action, applied);
    }
  }

  // the controller's model files: the packaged f-hat and Pendulum networks as payloads (wrapped
  // by the harness) for every role they fit, and once as whole files (first byte 12 + role)
  {
    const fs::path f_hat = models / "f_hat/Pendulum-v1.mlp", pendulum = models / "world/Pendulum-v1";
    const std::vector<std::pair<std::string, fs::path>> files = {{"f_hat", f_hat},
                                                                 {"critic0", pendulum / "critic0.mlp"},
                                                                 {"critic1", pendulum / "critic1.mlp"},
                                                                 {"actor", pendulum / "actor.mlp"}};
    for (const auto& [name, file] : files) {
      const std::string payload = Payload(file, "COPACMLP");
      put("fuzz_controller_model", name + "_load", std::string(1, '\0') + payload);
      const int role = name == "f_hat" ? 1 : name == "critic0" ? 2 : name == "critic1" ? 3 : 0;
      if (role != 0) put("fuzz_controller_model", name + "_init", std::string(1, static_cast<char>(role)) + payload);
      put("fuzz_controller_model", name + "_whole", std::string(1, static_cast<char>(12 + role)) + ReadAll(file));
    }
  }
  std::cout << "wrote " << count << " seed files under " << out << "\n";
  return 0;
}
