// Elementwise activation functions and their derivatives.
#pragma once

#include <string>

#include "nn/types.h"

namespace copac::nn {

enum class Activation { kIdentity = 0, kRelu = 1, kTanh = 2, kSilu = 3 };

// Parses "identity", "relu", "tanh" or "silu"; throws std::invalid_argument otherwise.
Activation ParseActivation(const std::string& name);
std::string ActivationName(Activation activation);

// out = f(z). out and z have the same shape; they may not alias.
void ApplyActivation(Activation activation, const Matrix& z, Matrix& out);

// grad *= f'(z), where a = f(z) was computed by ApplyActivation (tanh uses a, silu uses z).
void MultiplyByDerivative(Activation activation, const Matrix& z, const Matrix& a, Matrix& grad);

}  // namespace copac::nn
