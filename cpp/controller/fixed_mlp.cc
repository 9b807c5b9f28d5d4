#include "controller/fixed_mlp.h"

#include <utility>

namespace copac::controller {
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
  transposed_offset_.clear();
  int offset = 0, transposed = 0;
  for (int l = 0; l < num_layers(); ++l) {
    weight_offset_.push_back(offset);
    transposed_offset_.push_back(transposed);
    offset += shape_.sizes[l] * shape_.sizes[l + 1];
    transposed += shape_.sizes[l] * shape_.sizes[l + 1];
    bias_offset_.push_back(offset);
    offset += shape_.sizes[l + 1];
  }
  transposed_.assign(transposed, 0.0f);
  for (int l = 0; l < num_layers(); ++l) {
    Eigen::Map<nn::Matrix>(transposed_.data() + transposed_offset_[l], shape_.sizes[l], shape_.sizes[l + 1]) =
        weight(l).transpose();
  }
}

void FixedMlpPass::Resize(const FixedMlp& net, int rows, int fixed_inputs, bool gradient) {
  const int layers = net.num_layers();
  fixed_ = fixed_inputs;
  bias0_ = net.bias(0);
  grad_input_ = nn::Matrix::Zero(gradient ? rows : 0, net.input_size() - fixed_inputs);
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
  // b + sum_i fixed_i W^T.row(i): rows of W^T are contiguous
  bias0_ = net.bias(0);
  const auto w = net.weight_t(0);
  for (int i = 0; i < fixed_; ++i) bias0_ += fixed[i] * w.row(i);
}

const nn::Matrix& FixedMlpPass::Forward(const FixedMlp& net, const float* input, Eigen::Index ld,
                                        Eigen::Index n) noexcept {
  for (int l = 0; l < net.num_layers(); ++l) {
    // layer 0 reads only the varying inputs, W^T's rows from fixed_ on, with the folded bias
    const float* in = l == 0 ? input : a_[l - 1].data();
    const Eigen::Index in_ld = l == 0 ? ld : a_[l - 1].cols();
    const Eigen::Index k = net.shape().sizes[l] - (l == 0 ? fixed_ : 0);
    nn::Matrix& a = a_[l];
    const Eigen::Index width = a.cols();
    const float* wt = net.weight_t(l).data() + (l == 0 ? fixed_ * width : 0);
    const float* bias = l == 0 ? bias0_.data() : net.bias(l).data();
    DenseProduct(in, in_ld, n, k, wt, width, width, bias, net.activation(l), a.data(), width,
                 z_[l].size() ? z_[l].data() : nullptr);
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
    // dL/d input = delta W (W out x in, row-major: an output's weights to every input consecutive)
    const Eigen::Index width = delta.cols(), in = net.shape().sizes[l];
    if (l == 0) {
      // only the varying inputs: the fixed ones' gradient is never read. Each is a dot product of
      // delta's row with that input's (contiguous) row of W^T.
      const auto wt = net.weight_t(0);
      for (Eigen::Index r = 0; r < delta.rows(); ++r) {
        for (Eigen::Index j = 0; j < grad_input_.cols(); ++j) {
          grad_input_(r, j) = delta.row(r).dot(wt.row(fixed_ + j));
        }
      }
      break;
    }
    nn::Matrix& next = delta_[l - 1];
    DenseProduct(delta.data(), width, delta.rows(), width, net.weight(l).data(), in, in, nullptr, Act::kIdentity,
                 next.data(), in, nullptr);
  }
  return grad_input_;
}

size_t FixedMlpPass::bytes() const {
  size_t floats = bias0_.size() + grad_input_.size();
  for (const auto* v : {&z_, &a_, &delta_}) {
    for (const nn::Matrix& m : *v) floats += m.size();
  }
  return floats * sizeof(float);
}

}  // namespace copac::controller
