// The product of the controller's dense layers, written for its shapes: a few to a few hundred
// rows through layers 1 to 256 wide, the weights laid out so that a row's outputs are
// consecutive and one input scales a whole vector of them. It keeps a block of rows x outputs in
// registers across the inner dimension, starts it from the bias and applies ReLU as it stores (no
// second pass; tanh and SiLU, which only output layers use here, take one over the outputs);
// Eigen's general products spend more on packing and on their own dispatch at these sizes than on
// the arithmetic. Fixed-size Eigen arrays carry the vectors, so the same code compiles to AVX-512,
// AVX2 or NEON. No allocation, no exceptions.
#pragma once

#include <Eigen/Core>

namespace copac::controller {

// The activation codes of the MLP file format (nn/activation.h's Activation values).
enum class Act { kIdentity = 0, kRelu = 1, kTanh = 2, kSilu = 3 };

// y = act(bias + x * w) for n rows: x is n x k (row stride ldx), w k x m (row stride ldw >= m),
// bias m entries or null for none, y n x m (row stride ldy). With `pre` (n x m, row stride
// ldy), the pre-activations are stored there too (SiLU's derivative needs them).
// A layer's forward pass is this with w = W^T; the gradient with respect to its inputs,
// dL/dx = dL/dz * W, is this with w = W, no bias and the identity.
void DenseProduct(const float* x, Eigen::Index ldx, Eigen::Index n, Eigen::Index k, const float* w, Eigen::Index ldw,
                  Eigen::Index m, const float* bias, Act act, float* y, Eigen::Index ldy, float* pre) noexcept;

}  // namespace copac::controller
