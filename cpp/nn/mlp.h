// A fully connected network in float32 with batched forward and backward passes.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "nn/activation.h"
#include "nn/binary_io.h"
#include "nn/types.h"

namespace copac::nn {

struct MlpSettings {
  std::vector<int> sizes;                  // widths from input to output, e.g. {3, 64, 64, 1}
  Activation hidden = Activation::kRelu;   // after every layer but the last
  Activation output = Activation::kIdentity;  // after the last layer
  // Throws std::invalid_argument naming the offending field.
  void Validate() const;
};

// y = f_L(W_L ... f_1(W_1 x + b_1) ... + b_L), weights stored as W (out x in), like PyTorch.
//
// All parameters live in one flat vector (layer by layer: W row-major, then b) so optimisers,
// Polyak averaging and checkpoints treat a network as a single array. Forward caches what
// Backward needs; the caches are sized on the first call at a batch size and reused, so
// forward and backward do not allocate while the batch size stays the same.
class Mlp {
 public:
  explicit Mlp(MlpSettings settings);

  // PyTorch's nn.Linear default: W and b ~ U(-1/sqrt(in), 1/sqrt(in)).
  void InitUniform(std::mt19937_64& rng);

  // x: B x input_size. Returns B x output_size, owned by this object (valid until next call).
  const Matrix& Forward(const Eigen::Ref<const Matrix>& x);

  // grad_out: dL/dy for the last Forward's batch. Overwrites the parameter gradients
  // (gradients()) and returns dL/dx (B x input_size).
  const Matrix& Backward(const Eigen::Ref<const Matrix>& grad_out);

  // Like Backward but leaves the parameter gradients alone: for gradients of a fixed network
  // with respect to its input (dQ/da in SAC's actor loss, the stimulation search).
  const Matrix& InputGradient(const Eigen::Ref<const Matrix>& grad_out);

  int input_size() const { return settings_.sizes.front(); }
  int output_size() const { return settings_.sizes.back(); }
  int num_layers() const { return static_cast<int>(settings_.sizes.size()) - 1; }
  const MlpSettings& settings() const { return settings_; }

  Vector& parameters() { return params_; }
  const Vector& parameters() const { return params_; }
  const Vector& gradients() const { return grads_; }
  // Copies `values` into the parameters; throws if the size differs.
  void SetParameters(const Eigen::Ref<const Vector>& values);

  // Views of one layer's weights (out x in) and bias (out).
  Eigen::Map<Matrix> weight(int layer);
  Eigen::Map<const Matrix> weight(int layer) const;
  Eigen::Map<Vector> bias(int layer);
  Eigen::Map<const Vector> bias(int layer) const;

  // Architecture and parameters, for embedding in larger checkpoints.
  void Serialize(BinaryWriter& out) const;
  static Mlp Deserialize(BinaryReader& in);

  // A standalone checksummed file (magic "COPACMLP", version 1).
  void Save(const std::string& path) const;
  static Mlp Load(const std::string& path);

 private:
  const Matrix& BackwardImpl(const Eigen::Ref<const Matrix>& grad_out, bool param_grads);
  Activation LayerActivation(int layer) const {
    return layer == num_layers() - 1 ? settings_.output : settings_.hidden;
  }

  MlpSettings settings_;
  std::vector<int> weight_offset_;  // per layer, into params_
  std::vector<int> bias_offset_;
  Vector params_;
  Vector grads_;
  // caches of the last forward pass: input, pre-activations z_l, activations a_l
  Matrix input_;
  std::vector<Matrix> z_;
  std::vector<Matrix> a_;
  // backward scratch: the gradient flowing into layer l's output, and dL/dx
  std::vector<Matrix> delta_;
  Matrix grad_input_;
};

}  // namespace copac::nn
