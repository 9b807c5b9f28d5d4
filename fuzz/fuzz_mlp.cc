// Mlp::Deserialize on an untrusted payload (what follows the header of a .mlp file); an accepted
// network must also run a forward pass.
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "nn/mlp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data), size), "MLP file 'fuzz.mlp'");
  copac::fuzz::LoadOrRefuse(
      [&] {
        copac::nn::Mlp mlp = copac::nn::Mlp::Deserialize(in);
        in.ExpectEnd();
        const int width = mlp.settings().sizes.front();
        copac::nn::Matrix x = copac::nn::Matrix::Constant(1, width, 0.5f);
        const copac::nn::Matrix& y = mlp.Forward(x);
        COPAC_FUZZ_REQUIRE(y.rows() == 1 && y.cols() == mlp.settings().sizes.back(), "forward shape");
      },
      "fuzz.mlp");
  return 0;
}
