#include "controller/dense_kernel.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "support/alloc_counter.h"

namespace copac::controller {
namespace {

double Activated(Act act, double z) {
  switch (act) {
    case Act::kIdentity: return z;
    case Act::kRelu: return z > 0 ? z : 0;
    case Act::kTanh: return std::tanh(z);
    case Act::kSilu: return z / (1 + std::exp(-z));
  }
  return z;
}

// DenseProduct against a plain double-precision loop over the shapes that the kernel splits into
// blocks differently: rows across its 8-, 4-, 2- and 1-row blocks, outputs across 4, 3, 2 and 1
// vectors, the 8- and 4-wide tails and single columns (contiguous or strided), every activation,
// with and without a bias, row strides wider than the rows, and the pre-activations. Entries past
// each row's m outputs must stay untouched.
TEST(DenseProduct, EqualsAPlainLoopOnEveryBlockShape) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float kUntouched = 777.0f;
  size_t allocations = 0, checked = 0;
  for (int n : {1, 2, 3, 4, 5, 7, 8, 9, 17}) {
    for (int m : {1, 3, 4, 7, 8, 12, 16, 17, 31, 32, 33, 48, 64, 65, 100}) {
      for (int k : {1, 2, 5, 33}) {
        for (Act act : {Act::kIdentity, Act::kRelu, Act::kTanh, Act::kSilu}) {
          for (bool with_bias : {false, true}) {
            const int ldx = k + 1, ldw = m + (k % 2 ? 3 : 0), ldy = m + 2;
            std::vector<float> x(n * ldx), w(k * ldw), bias(m), y(n * ldy, kUntouched), pre(n * ldy, kUntouched);
            for (float& v : x) v = u(rng);
            for (float& v : w) v = u(rng);
            for (float& v : bias) v = u(rng);
            {
              testing::AllocationCounter counter;
              DenseProduct(x.data(), ldx, n, k, w.data(), ldw, m, with_bias ? bias.data() : nullptr, act, y.data(), ldy,
                           pre.data());
              allocations += counter.count();
            }
            for (int r = 0; r < n; ++r) {
              for (int o = 0; o < ldy; ++o) {
                const float got = y[r * ldy + o], got_pre = pre[r * ldy + o];
                if (o >= m) {
                  ASSERT_EQ(got, kUntouched) << "n " << n << " m " << m << " k " << k << ": column " << o;
                  ASSERT_EQ(got_pre, kUntouched);
                  continue;
                }
                double z = with_bias ? bias[o] : 0.0, scale = 1.0 + std::abs(z);
                for (int j = 0; j < k; ++j) {
                  z += double(x[r * ldx + j]) * w[j * ldw + o];
                  scale += std::abs(double(x[r * ldx + j]) * w[j * ldw + o]);
                }
                const double tol = 2e-6 * scale;
                ASSERT_NEAR(got_pre, z, tol) << "n " << n << " m " << m << " k " << k << " row " << r << " col " << o;
                ASSERT_NEAR(got, Activated(act, z), tol)
                    << "n " << n << " m " << m << " k " << k << " act " << int(act) << " row " << r << " col " << o;
                ++checked;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(checked, 100000u);
}

// Without pre, the outputs are the same and nothing else is written (a null pointer is never
// dereferenced: the ASan build would say so).
TEST(DenseProduct, WritesNoPreActivationsWhenNotAsked) {
  const int n = 5, k = 3, m = 20;
  std::vector<float> x(n * k, 0.5f), w(k * m, -0.25f), bias(m, 0.125f), y(n * m), y_pre(n * m), pre(n * m);
  DenseProduct(x.data(), k, n, k, w.data(), m, m, bias.data(), Act::kRelu, y.data(), m, nullptr);
  DenseProduct(x.data(), k, n, k, w.data(), m, m, bias.data(), Act::kRelu, y_pre.data(), m, pre.data());
  EXPECT_EQ(y, y_pre);
  // 0.125 - 3 * 0.125 < 0: ReLU clips every output, the pre-activations keep the value
  EXPECT_EQ(y[0], 0.0f);
  EXPECT_FLOAT_EQ(pre[0], 0.125f - 3 * 0.125f);
}

}  // namespace
}  // namespace copac::controller
