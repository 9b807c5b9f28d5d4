// Elementwise activation functions and their derivatives.
#pragma once

#include <string>

#include "nn/types.h"

namespace copac::nn {

enum class Activation { kIdentity = 0, kRelu = 1, kTanh = 2, kSilu = 3 };

// Parses "identity", "relu", "tanh" or "silu"; throws std::invalid_argument otherwise.
Activation ParseActivation(const std::string& name);
std::string ActivationName(Activation activation);

// out = f(z), elementwise; out may be z itself (an in-place activation).
void ApplyActivation(Activation activation, const Matrix& z, Matrix& out);

// Only SiLU's derivative needs the pre-activation; the others are functions of a = f(z).
inline bool NeedsPreActivation(Activation activation) { return activation == Activation::kSilu; }

// grad *= f'(z), where a = f(z). relu and tanh read a, silu reads z (z is unused otherwise).
void MultiplyByDerivative(Activation activation, const Matrix& z, const Matrix& a, Matrix& grad);

}  // namespace copac::nn
