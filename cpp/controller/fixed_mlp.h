// An inference-only copy of nn::Mlp for the controller: the same layout (W out x in row-major,
// then b, layer by layer) and activations, plus each W transposed, so that both the forward pass
// (x W^T) and the input gradient (delta W) read their weights with the outputs consecutive
// (controller/dense_kernel.h). Every buffer is sized once for a fixed batch, and the passes
// neither allocate, nor throw, nor call BLAS (plain Eigen, so it cross-compiles).
#pragma once

#include <cstddef>
#include <vector>

#include "controller/dense_kernel.h"
#include "nn/types.h"

namespace copac::controller {

struct FixedMlpShape {
  std::vector<int> sizes;  // widths from input to output
  Act hidden = Act::kRelu;
  Act output = Act::kIdentity;
  long long ParameterCount() const;
};

class FixedMlp {
 public:
  FixedMlp() = default;
  // Takes the architecture and parameters (ParameterCount() floats); the caller has checked them.
  void Assign(FixedMlpShape shape, std::vector<float> parameters);

  int input_size() const { return shape_.sizes.front(); }
  int output_size() const { return shape_.sizes.back(); }
  int num_layers() const { return static_cast<int>(shape_.sizes.size()) - 1; }
  const FixedMlpShape& shape() const { return shape_; }
  const std::vector<float>& parameters() const { return params_; }
  // parameters plus the transposed weights: what the network occupies
  size_t bytes() const { return sizeof(float) * (params_.size() + transposed_.size()); }
  bool empty() const { return shape_.sizes.empty(); }

  Eigen::Map<const nn::Matrix> weight(int layer) const {
    return {params_.data() + weight_offset_[layer], shape_.sizes[layer + 1], shape_.sizes[layer]};
  }
  // W^T (in x out, row-major): row i holds input i's weights to every output.
  Eigen::Map<const nn::Matrix> weight_t(int layer) const {
    return {transposed_.data() + transposed_offset_[layer], shape_.sizes[layer], shape_.sizes[layer + 1]};
  }
  Eigen::Map<const nn::RowVector> bias(int layer) const {
    return {params_.data() + bias_offset_[layer], shape_.sizes[layer + 1]};
  }
  Act activation(int layer) const { return layer == num_layers() - 1 ? shape_.output : shape_.hidden; }

 private:
  FixedMlpShape shape_;
  std::vector<float> params_, transposed_;
  std::vector<int> weight_offset_, bias_offset_, transposed_offset_;
};

// One batch's forward caches and backward scratch for one network. The first `fixed_inputs`
// input columns are the same for every row (the observation, in the controller's objective):
// SetFixedInputs folds them into layer 0's bias once, so the passes multiply only the columns
// that vary (the stimulation or the action) and nothing copies the observation into every row.
class FixedMlpPass {
 public:
  // Sizes every buffer for `rows` inputs to `net` (the only allocation); without `gradient`
  // the backward buffers stay empty and InputGradient must not be called.
  void Resize(const FixedMlp& net, int rows, int fixed_inputs, bool gradient);

  // fixed: fixed_inputs values, the first input columns of every row until the next call.
  void SetFixedInputs(const FixedMlp& net, const float* fixed) noexcept;
  // input: rows x (input_size - fixed_inputs), the varying columns; returns rows x output_size.
  const nn::Matrix& Forward(const FixedMlp& net, const nn::Matrix& input) noexcept {
    return Forward(net, input.data(), input.cols(), input.rows());
  }
  // The same for n <= rows rows of a row-major array (row stride ld); the first n rows of the
  // returned buffer are the outputs.
  const nn::Matrix& Forward(const FixedMlp& net, const float* input, Eigen::Index ld, Eigen::Index n) noexcept;
  // The last Forward's output buffer.
  const nn::Matrix& output() const { return a_.back(); }
  // dL/dx for the varying columns (rows x (input_size - fixed_inputs)) for dL/dy = grad_out
  // (rows x output_size) at the last Forward, which must have been of all rows.
  const nn::Matrix& InputGradient(const FixedMlp& net, const nn::Matrix& grad_out) noexcept;

  size_t bytes() const;

 private:
  int fixed_ = 0;
  nn::RowVector bias0_;  // layer 0's bias plus the fixed columns' share
  nn::Matrix grad_input_;
  std::vector<nn::Matrix> z_, a_, delta_;  // z_ only where the activation's derivative needs it
};

}  // namespace copac::controller
