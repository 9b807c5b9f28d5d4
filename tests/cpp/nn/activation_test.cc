#include "nn/activation.h"

#include <gtest/gtest.h>

namespace copac::nn {
namespace {

TEST(Activation, ParsesNamesAndRejectsUnknown) {
  for (Activation a : {Activation::kIdentity, Activation::kRelu, Activation::kTanh, Activation::kSilu}) {
    EXPECT_EQ(ParseActivation(ActivationName(a)), a);
  }
  EXPECT_THROW(ParseActivation("sigmoid"), std::invalid_argument);
}

TEST(Activation, ValuesMatchDefinitions) {
  Matrix z(1, 3);
  z << -1.5f, 0.0f, 2.0f;
  Matrix out;
  ApplyActivation(Activation::kRelu, z, out);
  EXPECT_FLOAT_EQ(out(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(out(0, 2), 2.0f);
  ApplyActivation(Activation::kTanh, z, out);
  EXPECT_FLOAT_EQ(out(0, 0), std::tanh(-1.5f));
  ApplyActivation(Activation::kSilu, z, out);
  EXPECT_FLOAT_EQ(out(0, 2), 2.0f / (1.0f + std::exp(-2.0f)));
  EXPECT_FLOAT_EQ(out(0, 1), 0.0f);
}

// f'(z) by central differences in double, for every activation
TEST(Activation, DerivativesMatchFiniteDifferences) {
  Matrix z(1, 5);
  z << -2.0f, -0.3f, 0.4f, 1.1f, 3.0f;
  for (Activation a : {Activation::kIdentity, Activation::kRelu, Activation::kTanh, Activation::kSilu}) {
    Matrix out, plus, minus;
    ApplyActivation(a, z, out);
    Matrix grad = Matrix::Ones(1, 5);
    MultiplyByDerivative(a, z, out, grad);
    const float h = 1e-3f;
    ApplyActivation(a, (z.array() + h).matrix(), plus);
    ApplyActivation(a, (z.array() - h).matrix(), minus);
    for (int i = 0; i < 5; ++i) {
      const float numeric = (plus(0, i) - minus(0, i)) / (2 * h);
      EXPECT_NEAR(grad(0, i), numeric, 2e-3) << ActivationName(a) << " at z=" << z(0, i);
    }
  }
}

}  // namespace
}  // namespace copac::nn
