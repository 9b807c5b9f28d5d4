// A fully connected network in float32 with batched forward and backward passes.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "nn/activation.h"
#include "nn/binary_io.h"
#include "nn/types.h"

namespace copac::nn {

// The per-batch caches of one forward/backward pass. A network can be run on several
// batches at once (say a critic on (s, a) and on (s, a_pi)) by giving each its own workspace;
// the matrices are sized on first use at a batch size and then reused without allocating.
struct MlpWorkspace {
  Matrix input;                  // the forward input, B x input_size
  std::vector<Matrix> z;         // pre-activations per layer (only where f' needs them)
  std::vector<Matrix> a;         // activations per layer (a.back() is the output)
  std::vector<Matrix> delta;     // backward scratch: dL/da_l, then dL/dz_l
  Matrix grad_input;             // dL/dx
  std::vector<Matrix> weight_t;  // W^T per layer, for the products that run faster on it
};

// Bounds on what a network may be, so that sizes from a file or a caller cannot overflow a
// parameter count or exhaust memory: widths up to 65536, at most 2^27 parameters (512 MiB).
constexpr int kMaxMlpWidth = 1 << 16;
constexpr long long kMaxMlpParameters = 1LL << 27;

struct MlpSettings {
  std::vector<int> sizes;                     // widths from input to output, e.g. {3, 64, 64, 1}
  Activation hidden = Activation::kRelu;      // after every layer but the last
  Activation output = Activation::kIdentity;  // after the last layer
  // Throws std::invalid_argument naming the offending field, its bound and its value.
  void Validate() const;
  // Weights and biases of the network these settings describe (valid settings only).
  long long ParameterCount() const;
};

// in -> hidden[0] -> ... -> out, the usual shape of every network in this project.
MlpSettings StackedMlp(int in, const std::vector<int>& hidden, int out, Activation hidden_activation,
                       Activation output_activation);

// y = f_L(W_L ... f_1(W_1 x + b_1) ... + b_L), weights stored as W (out x in), like PyTorch.
//
// All parameters live in one flat vector (layer by layer: W row-major, then b) so optimisers,
// Polyak averaging and checkpoints treat a network as a single array. Forward caches what
// Backward needs in a workspace (the network's own one unless the caller passes another);
// forward and backward do not allocate while a workspace's batch size stays the same.
class Mlp {
 public:
  explicit Mlp(MlpSettings settings);

  // PyTorch's nn.Linear default: W and b ~ U(-1/sqrt(in), 1/sqrt(in)).
  void InitUniform(std::mt19937_64& rng);

  // x: B x input_size. Returns B x output_size, owned by the workspace (valid until its next use).
  const Matrix& Forward(const Eigen::Ref<const Matrix>& x, MlpWorkspace& ws) const;
  const Matrix& Forward(const Eigen::Ref<const Matrix>& x) { return Forward(x, own_); }

  // grad_out: dL/dy for the workspace's last forward batch. Overwrites the parameter gradients
  // (gradients()) and returns dL/dx (B x input_size); input_grad = false skips dL/dx (the
  // returned matrix is then stale), which saves a product when only the parameters learn.
  const Matrix& Backward(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws, bool input_grad = true);
  const Matrix& Backward(const Eigen::Ref<const Matrix>& grad_out) { return Backward(grad_out, own_); }

  // Like Backward but leaves the parameter gradients alone: for gradients of a fixed network
  // with respect to its input (dQ/da in SAC's actor loss, the stimulation search).
  const Matrix& InputGradient(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws) const;
  const Matrix& InputGradient(const Eigen::Ref<const Matrix>& grad_out) { return InputGradient(grad_out, own_); }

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
  // Reads what Serialize wrote into this network's parameters; throws std::runtime_error naming
  // `what` if the stored architecture (sizes, activations) is not this one.
  void DeserializeParameters(BinaryReader& in, const char* what);

  // A standalone checksummed file (magic "COPACMLP", version 1).
  void Save(const std::string& path) const;
  static Mlp Load(const std::string& path);

 private:
  // param_grads: where to write dL/dparameters, or nullptr to skip them
  const Matrix& BackwardImpl(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws, Vector* param_grads,
                             bool input_grad) const;
  Activation LayerActivation(int layer) const {
    return layer == num_layers() - 1 ? settings_.output : settings_.hidden;
  }

  MlpSettings settings_;
  std::vector<int> weight_offset_;  // per layer, into params_
  std::vector<int> bias_offset_;
  Vector params_;
  Vector grads_;
  MlpWorkspace own_;  // for callers that run one batch at a time
};

}  // namespace copac::nn
