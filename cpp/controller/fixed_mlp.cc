#include "controller/fixed_mlp.h"

#include <utility>

namespace copac::controller {
namespace {
// Up to this many rows (the climbing starts), one matrix-vector product per row beats a matrix
// product, whose packing costs more than it saves on so few rows.
constexpr Eigen::Index kRowwiseBatch = 8;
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

void FixedMlpPass::Resize(const FixedMlp& net, int rows, bool gradient) {
  const int layers = net.num_layers();
  input_ = nn::Matrix::Zero(rows, net.input_size());
  grad_input_ = nn::Matrix::Zero(gradient ? rows : 0, net.input_size());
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

const nn::Matrix& FixedMlpPass::Forward(const FixedMlp& net) noexcept {
  const int layers = net.num_layers();
  for (int l = 0; l < layers; ++l) {
    const nn::Matrix& in = l == 0 ? input_ : a_[l - 1];
    nn::Matrix& a = a_[l];
    // same-size products into sized matrices: no allocation (packing buffers on the stack,
    // EIGEN_STACK_ALLOCATION_LIMIT)
    if (in.rows() <= kRowwiseBatch) {
      // one dot product per row and output (rows of the input and of W are both contiguous)
      a.noalias() = in.lazyProduct(net.weight(l).transpose());
    } else {
      a.noalias() = in * net.weight(l).transpose();
    }
    switch (net.activation(l)) {
      case Act::kIdentity: a.rowwise() += net.bias(l); break;
      case Act::kRelu: a = (a.rowwise() + net.bias(l)).cwiseMax(0.0f); break;
      case Act::kTanh:
        a.rowwise() += net.bias(l);
        a = a.array().tanh();
        break;
      case Act::kSilu:
        a.rowwise() += net.bias(l);
        z_[l] = a;
        a = z_[l].array() / (1.0f + (-z_[l].array()).exp());
        break;
    }
  }
  return a_.back();
}

const nn::Matrix& FixedMlpPass::InputGradient(const FixedMlp& net, const nn::Matrix& grad_out,
                                              int first_input) noexcept {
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
      // only the inputs the caller reads (the stimulation or action columns)
      const int cols = net.input_size() - first_input;
      auto w = net.weight(0).rightCols(cols);
      auto next = grad_input_.rightCols(cols);
      if (delta.rows() <= kRowwiseBatch) {
        for (Eigen::Index r = 0; r < delta.rows(); ++r) next.row(r).noalias() = delta.row(r) * w;
      } else {
        next.noalias() = delta * w;
      }
      break;
    }
    nn::Matrix& next = delta_[l - 1];
    if (delta.rows() <= kRowwiseBatch) {
      for (Eigen::Index r = 0; r < delta.rows(); ++r) next.row(r).noalias() = delta.row(r) * net.weight(l);
    } else {
      next.noalias() = delta * net.weight(l);
    }
  }
  return grad_input_;
}

size_t FixedMlpPass::bytes() const {
  size_t floats = input_.size() + grad_input_.size();
  for (const auto* v : {&z_, &a_, &delta_}) {
    for (const nn::Matrix& m : *v) floats += m.size();
  }
  return floats * sizeof(float);
}

}  // namespace copac::controller
