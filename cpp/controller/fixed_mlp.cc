#include "controller/fixed_mlp.h"

#include <utility>

namespace copac::controller {
namespace {
// Up to this many rows (the climbing starts), one matrix-vector product per row beats a matrix
// product, whose packing costs more than it saves on so few rows.
constexpr Eigen::Index kRowwiseBatch = 8;
// Up to this many varying inputs (the stimulation channels, a Pendulum's one action), layer 0 is
// the folded bias plus that many scaled rows of its transposed weights, per row: a matrix product
// with an inner dimension of 1 or 2 spends its time packing.
constexpr int kFewVaryingInputs = 8;

// a = bias + in * w^T, the bias first so that the product accumulates onto it (one pass fewer).
// (Templates over the weight and bias expressions: converting a Map to a matrix would allocate.)
template <class Weights, class Bias>
void Affine(const nn::Matrix& in, const Weights& w, const Bias& bias, nn::Matrix& a) {
  a.rowwise() = bias;
  if (in.rows() <= kRowwiseBatch) {
    for (Eigen::Index r = 0; r < in.rows(); ++r) a.row(r).noalias() += in.row(r) * w.transpose();
  } else {
    a.noalias() += in * w.transpose();
  }
}

// The activation in place over the pre-activations in a; SiLU keeps them in z for its derivative.
void Activate(Act act, nn::Matrix& a, nn::Matrix& z) {
  switch (act) {
    case Act::kIdentity: break;
    case Act::kRelu: a = a.cwiseMax(0.0f); break;
    case Act::kTanh: a = a.array().tanh(); break;
    case Act::kSilu:
      z = a;
      a = z.array() / (1.0f + (-z.array()).exp());
      break;
  }
}

// out = delta * w (dL/d input from dL/d pre-activation), row by row for small batches.
template <class Weights>
void Backward(const nn::Matrix& delta, const Weights& w, nn::Matrix& out) {
  if (delta.rows() <= kRowwiseBatch) {
    for (Eigen::Index r = 0; r < delta.rows(); ++r) out.row(r).noalias() = delta.row(r) * w;
  } else {
    out.noalias() = delta * w;
  }
}

}  // namespace

long long FixedMlpShape::ParameterCount() const {
  long long count = 0;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) count += (1LL * sizes[l] + 1) * sizes[l + 1];
  return count;
}

void FixedMlp::Assign(FixedMlpShape shape, std::vector<float> parameters) {
  shape_ = std::move(shape);
  params_ = std::move(parameters);
  weight_offset_.clear();
  bias_offset_.clear();
  int offset = 0;
  for (int l = 0; l < num_layers(); ++l) {
    weight_offset_.push_back(offset);
    offset += shape_.sizes[l] * shape_.sizes[l + 1];
    bias_offset_.push_back(offset);
    offset += shape_.sizes[l + 1];
  }
}

void FixedMlpPass::Resize(const FixedMlp& net, int rows, int fixed_inputs, bool gradient) {
  const int layers = net.num_layers();
  const int varying = net.input_size() - fixed_inputs;
  fixed_ = fixed_inputs;
  bias0_ = net.bias(0);
  if (varying <= kFewVaryingInputs) {
    varying_w0t_ = net.weight(0).rightCols(varying).transpose();
  } else {
    varying_w0t_.resize(0, 0);
  }
  grad_input_ = nn::Matrix::Zero(gradient ? rows : 0, varying);
  z_.assign(layers, nn::Matrix());
  a_.assign(layers, nn::Matrix());
  delta_.assign(layers, nn::Matrix());
  for (int l = 0; l < layers; ++l) {
    const int width = net.shape().sizes[l + 1];
    a_[l] = nn::Matrix::Zero(rows, width);
    if (gradient) delta_[l] = nn::Matrix::Zero(rows, width);
    if (net.activation(l) == Act::kSilu) z_[l] = nn::Matrix::Zero(rows, width);
  }
}

void FixedMlpPass::SetFixedInputs(const FixedMlp& net, const float* fixed) noexcept {
  bias0_ = net.bias(0);
  if (fixed_ == 0) return;
  const Eigen::Map<const nn::Vector> x(fixed, fixed_);
  bias0_.transpose().noalias() += net.weight(0).leftCols(fixed_) * x;
}

const nn::Matrix& FixedMlpPass::Forward(const FixedMlp& net, const nn::Matrix& input) noexcept {
  // same-size products into sized matrices: no allocation (packing buffers on the stack,
  // EIGEN_STACK_ALLOCATION_LIMIT)
  nn::Matrix& a0 = a_[0];
  if (varying_w0t_.rows() > 0) {
    for (Eigen::Index r = 0; r < input.rows(); ++r) {
      auto row = a0.row(r);
      row = bias0_;
      for (Eigen::Index j = 0; j < varying_w0t_.rows(); ++j) row += input(r, j) * varying_w0t_.row(j);
    }
  } else {
    Affine(input, net.weight(0).rightCols(input.cols()), bias0_, a0);
  }
  Activate(net.activation(0), a0, z_[0]);
  for (int l = 1; l < net.num_layers(); ++l) {
    Affine(a_[l - 1], net.weight(l), net.bias(l), a_[l]);
    Activate(net.activation(l), a_[l], z_[l]);
  }
  return a_.back();
}

const nn::Matrix& FixedMlpPass::InputGradient(const FixedMlp& net, const nn::Matrix& grad_out) noexcept {
  const int last = net.num_layers() - 1;
  delta_[last] = grad_out;
  for (int l = last; l >= 0; --l) {
    nn::Matrix& delta = delta_[l];  // dL/da_l, turned into dL/dz_l in place
    switch (net.activation(l)) {
      case Act::kIdentity: break;
      case Act::kRelu: delta = (a_[l].array() > 0.0f).select(delta, 0.0f); break;
      case Act::kTanh: delta.array() *= 1.0f - a_[l].array().square(); break;
      case Act::kSilu: {
        auto s = 1.0f / (1.0f + (-z_[l].array()).exp());
        delta.array() *= s * (1.0f + z_[l].array() * (1.0f - s));
        break;
      }
    }
    if (l == 0) {
      // only the varying inputs: the fixed ones' gradient is never read
      Backward(delta, net.weight(0).rightCols(grad_input_.cols()), grad_input_);
      break;
    }
    Backward(delta, net.weight(l), delta_[l - 1]);
  }
  return grad_input_;
}

size_t FixedMlpPass::bytes() const {
  size_t floats = bias0_.size() + varying_w0t_.size() + grad_input_.size();
  for (const auto* v : {&z_, &a_, &delta_}) {
    for (const nn::Matrix& m : *v) floats += m.size();
  }
  return floats * sizeof(float);
}

}  // namespace copac::controller
