// Adam::Deserialize (the optimiser state inside every checkpoint). The first byte sets the
// network's parameter count; an accepted state must take a step (its moments are finite and the
// second one >= 0; how large a finite first moment may be is not a file-format question, so the
// parameters it produces are not checked).
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "nn/adam.h"
#include "nn/binary_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int n = 1 + data[0] % 64;
  copac::nn::Adam adam(copac::nn::AdamSettings{}, n);
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1),
                             "SAC checkpoint 'fuzz.sac'");
  const bool ok = copac::fuzz::LoadOrRefuse([&] { adam.Deserialize(in); }, "fuzz.sac");
  if (!ok) {
    COPAC_FUZZ_REQUIRE(adam.step_count() == 0 && adam.first_moment().isZero(0) && adam.second_moment().isZero(0),
                       "a refused state changed the optimiser");
    return 0;
  }
  copac::nn::Vector params = copac::nn::Vector::Constant(n, 0.1f), grads = copac::nn::Vector::Constant(n, 0.01f);
  const long t = adam.step_count();
  adam.Step(params, grads);
  COPAC_FUZZ_REQUIRE(adam.step_count() == t + 1, "the step count did not advance by one");
  return 0;
}
