// SacTrainer::Restore on an untrusted checkpoint payload (a .sac file after its header) for
// Pendulum-v1: settings, learner, Adam states, replay buffer, counters, RNGs and the task's saved
// state. An accepted checkpoint must continue its run for a few steps.
#include <cstdint>
#include <memory>
#include <string>

#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "rl/sac_trainer.h"
#include "sim/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data), size), "SAC checkpoint 'fuzz.sac'");
  copac::fuzz::LoadOrRefuse(
      [&] {
        auto trainer =
            copac::rl::SacTrainer::Restore(in, copac::sim::MakeTask("Pendulum-v1", copac::sim::DefaultModelRoot()));
        const long before = trainer->env_steps();
        // only small learners continue: a big one is legal but would take the fuzzer's time
        const auto& hidden = trainer->sac().settings().hidden;
        long width = 0;
        for (int h : hidden) width += h;
        if (width <= 256 && trainer->sac().settings().batch_size <= 256 &&
            trainer->sac().settings().gradient_steps <= 4) {
          try {
            trainer->Run(3);
            COPAC_FUZZ_REQUIRE(trainer->env_steps() == before + 3, "Run(3) did not take 3 steps");
          } catch (const std::runtime_error& e) {
            // finite but absurd weights may overflow in an update: the NaN guard must stop it
            COPAC_FUZZ_REQUIRE(std::string(e.what()).find("non-finite") != std::string::npos,
                               std::string("a resumed run failed: ") + e.what());
          }
        }
      },
      "fuzz.sac");
  return 0;
}
