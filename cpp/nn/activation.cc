#include "nn/activation.h"

#include <stdexcept>

namespace copac::nn {

Activation ParseActivation(const std::string& name) {
  if (name == "identity") return Activation::kIdentity;
  if (name == "relu") return Activation::kRelu;
  if (name == "tanh") return Activation::kTanh;
  if (name == "silu") return Activation::kSilu;
  throw std::invalid_argument("unknown activation '" + name + "' (expected identity, relu, tanh or silu)");
}

std::string ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kIdentity: return "identity";
    case Activation::kRelu: return "relu";
    case Activation::kTanh: return "tanh";
    case Activation::kSilu: return "silu";
  }
  return "unknown";
}

void ApplyActivation(Activation activation, const Matrix& z, Matrix& out) {
  switch (activation) {
    case Activation::kIdentity:
      if (&out != &z) out = z;
      break;
    case Activation::kRelu: out = z.cwiseMax(0.0f); break;
    case Activation::kTanh: out = z.array().tanh(); break;
    case Activation::kSilu: out = z.array() / (1.0f + (-z.array()).exp()); break;
  }
}

void MultiplyByDerivative(Activation activation, const Matrix& z, const Matrix& a, Matrix& grad) {
  (void)z;
  switch (activation) {
    case Activation::kIdentity: break;
    case Activation::kRelu: grad = (a.array() > 0.0f).select(grad, 0.0f); break;
    case Activation::kTanh: grad.array() *= 1.0f - a.array().square(); break;
    case Activation::kSilu: {
      // silu'(z) = s(z) * (1 + z * (1 - s(z))), s the logistic function.
      auto s = 1.0f / (1.0f + (-z.array()).exp());
      grad.array() *= s * (1.0f + z.array() * (1.0f - s));
      break;
    }
  }
}

}  // namespace copac::nn
