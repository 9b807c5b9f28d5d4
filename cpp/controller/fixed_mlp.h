// An inference-only copy of nn::Mlp for the controller: the same layout (W out x in row-major,
// then b, layer by layer) and activations, but every buffer is sized once for a fixed batch and
// the passes neither allocate, nor throw, nor call BLAS (plain Eigen, so it cross-compiles).
#pragma once

#include <cstddef>
#include <vector>

#include "nn/types.h"

namespace copac::controller {

// The activation codes of the MLP file format (nn/activation.h's Activation values).
enum class Act { kIdentity = 0, kRelu = 1, kTanh = 2, kSilu = 3 };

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
  bool empty() const { return shape_.sizes.empty(); }

  Eigen::Map<const nn::Matrix> weight(int layer) const {
    return {params_.data() + weight_offset_[layer], shape_.sizes[layer + 1], shape_.sizes[layer]};
  }
  Eigen::Map<const nn::RowVector> bias(int layer) const {
    return {params_.data() + bias_offset_[layer], shape_.sizes[layer + 1]};
  }
  Act activation(int layer) const { return layer == num_layers() - 1 ? shape_.output : shape_.hidden; }

 private:
  FixedMlpShape shape_;
  std::vector<float> params_;
  std::vector<int> weight_offset_, bias_offset_;
};

// One batch's forward caches and backward scratch for one network.
class FixedMlpPass {
 public:
  // Sizes every buffer for `rows` inputs to `net` (the only allocation); without `gradient`
  // the backward buffers stay empty and InputGradient must not be called.
  void Resize(const FixedMlp& net, int rows, bool gradient);

  // Fill input() (rows x input_size), then Forward; the output is rows x output_size.
  nn::Matrix& input() { return input_; }
  const nn::Matrix& Forward(const FixedMlp& net) noexcept;
  // dL/dx (rows x input_size) for dL/dy = grad_out (rows x output_size) at the last Forward;
  // only columns first_input.. are computed (the others keep stale values).
  const nn::Matrix& InputGradient(const FixedMlp& net, const nn::Matrix& grad_out, int first_input = 0) noexcept;

  size_t bytes() const;

 private:
  nn::Matrix input_, grad_input_;
  std::vector<nn::Matrix> z_, a_, delta_;  // z_ only where the activation's derivative needs it
};

}  // namespace copac::controller
