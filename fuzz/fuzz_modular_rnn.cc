// ModularRnn::Deserialize on an untrusted payload (a .rnn file after its header); an accepted
// network must also take steps.
#include <cstdint>
#include <string>
#include <vector>

#include "brain/modular_rnn.h"
#include "fuzz_check.h"
#include "nn/binary_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return copac::fuzz::LoadWholePayload<copac::brain::ModularRnn>(
      data, size, "modular RNN file 'fuzz.rnn'", "fuzz.rnn", [](copac::brain::ModularRnn& rnn) {
        Eigen::VectorXf x(rnn.units()), r(rnn.units());
        const Eigen::VectorXf s = Eigen::VectorXf::Constant(rnn.units_per_module(), 0.25f);
        std::vector<double> u(rnn.obs_dim(), 0.5), action(rnn.act_dim());
        rnn.ResetState(x, r);
        for (int t = 0; t < 3; ++t) rnn.Step(x, r, u.data(), s, action.data());
        for (double a : action) {
          COPAC_FUZZ_REQUIRE(!(a < -1.0 || a > 1.0), "an action outside [-1, 1]: " + std::to_string(a));
        }
      });
}
