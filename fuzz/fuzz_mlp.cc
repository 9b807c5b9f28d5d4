// Mlp::Deserialize on an untrusted payload (what follows the header of a .mlp file); an accepted
// network must also run a forward pass.
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "nn/mlp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return copac::fuzz::LoadWholePayload<copac::nn::Mlp>(
      data, size, "MLP file 'fuzz.mlp'", "fuzz.mlp", [](copac::nn::Mlp& mlp) {
        const int width = mlp.settings().sizes.front();
        copac::nn::Matrix x = copac::nn::Matrix::Constant(1, width, 0.5f);
        const copac::nn::Matrix& y = mlp.Forward(x);
        COPAC_FUZZ_REQUIRE(y.rows() == 1 && y.cols() == mlp.settings().sizes.back(), "forward shape");
      });
}
