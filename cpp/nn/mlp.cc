#include "nn/mlp.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>

#include "nn/gemm.h"

namespace copac::nn {

void MlpSettings::Validate() const {
  const FieldCheck check("MlpSettings");
  check.Require(sizes.size() >= 2, "sizes", "at least input and output widths",
                std::to_string(sizes.size()) + " entries");
  for (size_t i = 0; i < sizes.size(); ++i) {
    check.Require(sizes[i] >= 1 && sizes[i] <= kMaxMlpWidth, "sizes[" + std::to_string(i) + "]",
                  "in [1, " + std::to_string(kMaxMlpWidth) + "]", sizes[i]);
  }
  check.Require(ParameterCount() <= kMaxMlpParameters, "sizes",
                "at most " + std::to_string(kMaxMlpParameters) + " parameters",
                std::to_string(ParameterCount()) + " parameters");
}

long long MlpSettings::ParameterCount() const {
  long long count = 0;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) count += (1LL * sizes[l] + 1) * sizes[l + 1];
  return count;
}

MlpSettings StackedMlp(int in, const std::vector<int>& hidden, int out, Activation hidden_activation,
                       Activation output_activation) {
  MlpSettings settings;
  settings.sizes.push_back(in);
  settings.sizes.insert(settings.sizes.end(), hidden.begin(), hidden.end());
  settings.sizes.push_back(out);
  settings.hidden = hidden_activation;
  settings.output = output_activation;
  return settings;
}

Mlp::Mlp(MlpSettings settings) : settings_(std::move(settings)) {
  settings_.Validate();
  const int layers = num_layers();
  int offset = 0;  // fits: Validate bounds the count by kMaxMlpParameters
  for (int l = 0; l < layers; ++l) {
    weight_offset_.push_back(offset);
    offset += settings_.sizes[l] * settings_.sizes[l + 1];
    bias_offset_.push_back(offset);
    offset += settings_.sizes[l + 1];
  }
  params_ = Vector::Zero(offset);
  grads_ = Vector::Zero(offset);
}

void Mlp::InitUniform(std::mt19937_64& rng) {
  for (int l = 0; l < num_layers(); ++l) {
    const float bound = 1.0f / std::sqrt(static_cast<float>(settings_.sizes[l]));
    std::uniform_real_distribution<float> dist(-bound, bound);
    auto w = weight(l);
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = dist(rng);
    auto b = bias(l);
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = dist(rng);
  }
}

Eigen::Map<Matrix> Mlp::weight(int layer) {
  return {params_.data() + weight_offset_[layer], settings_.sizes[layer + 1], settings_.sizes[layer]};
}
Eigen::Map<const Matrix> Mlp::weight(int layer) const {
  return {params_.data() + weight_offset_[layer], settings_.sizes[layer + 1], settings_.sizes[layer]};
}
Eigen::Map<Vector> Mlp::bias(int layer) { return {params_.data() + bias_offset_[layer], settings_.sizes[layer + 1]}; }
Eigen::Map<const Vector> Mlp::bias(int layer) const {
  return {params_.data() + bias_offset_[layer], settings_.sizes[layer + 1]};
}

void Mlp::SetParameters(const Eigen::Ref<const Vector>& values) {
  if (values.size() != params_.size()) {
    throw std::invalid_argument("Mlp parameters should have size " + std::to_string(params_.size()) + ", got " +
                                std::to_string(values.size()));
  }
  params_ = values;
}

const Matrix& Mlp::Forward(const Eigen::Ref<const Matrix>& x, MlpWorkspace& ws) const {
  if (x.cols() != input_size()) {
    throw std::invalid_argument("Mlp input should have " + std::to_string(input_size()) + " columns, got " +
                                std::to_string(x.cols()));
  }
  const int layers = num_layers();
  if (static_cast<int>(ws.z.size()) != layers) {
    ws.z.resize(layers);
    ws.a.resize(layers);
    ws.delta.resize(layers);
    ws.weight_t.resize(layers);
  }
  ws.input = x;  // resizes only when the batch size changes
  for (int l = 0; l < layers; ++l) {
    const Matrix& in = l == 0 ? ws.input : ws.a[l - 1];
    // a_l = f(b + in W^T), computed in place; z_l is kept only where f' needs it
    Matrix& a = ws.a[l];
    a.resize(in.rows(), settings_.sizes[l + 1]);
    // OpenBLAS runs in W^T on its small-matrix kernel only for narrow outputs. Between 32 rows
    // (fewer do not repay copying W) and its small-matrix size limit, a transposed copy of W
    // and the plain product are faster: SAC's 64-64 update by about 12%.
    const double size = double(in.rows()) * in.cols() * a.cols();
    if (a.cols() % 16 == 0 && in.rows() >= 32 && size <= 1e6) {
      ws.weight_t[l] = weight(l).transpose();
      Gemm(in, ws.weight_t[l], a);
    } else {
      GemmTransB(in, weight(l), a);
    }
    const Activation f = LayerActivation(l);
    if (f == Activation::kRelu) {
      a = (a.rowwise() + bias(l).transpose()).cwiseMax(0.0f);  // bias and ReLU in one pass
    } else {
      a.rowwise() += bias(l).transpose();
      if (NeedsPreActivation(f)) ws.z[l] = a;
      ApplyActivation(f, a, a);
    }
  }
  return ws.a.back();
}

const Matrix& Mlp::Backward(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws, bool input_grad) {
  return BackwardImpl(grad_out, ws, &grads_, input_grad);
}

const Matrix& Mlp::InputGradient(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws) const {
  return BackwardImpl(grad_out, ws, nullptr, true);
}

const Matrix& Mlp::BackwardImpl(const Eigen::Ref<const Matrix>& grad_out, MlpWorkspace& ws, Vector* param_grads,
                                bool input_grad) const {
  const int last = num_layers() - 1;
  if (static_cast<int>(ws.a.size()) != num_layers() || grad_out.rows() != ws.a[last].rows() ||
      grad_out.cols() != output_size()) {
    const long rows = ws.a.empty() ? 0 : ws.a[last].rows();
    throw std::invalid_argument("Mlp backward gradient should be " + std::to_string(rows) + " x " +
                                std::to_string(output_size()) + " (the last forward batch), got " +
                                std::to_string(grad_out.rows()) + " x " + std::to_string(grad_out.cols()));
  }
  ws.delta[last] = grad_out;
  for (int l = last; l >= 0; --l) {
    Matrix& delta = ws.delta[l];  // dL/da_l, turned into dL/dz_l in place
    MultiplyByDerivative(LayerActivation(l), ws.z[l], ws.a[l], delta);
    const Matrix& in = l == 0 ? ws.input : ws.a[l - 1];
    if (param_grads) {
      Eigen::Map<Matrix> dw(param_grads->data() + weight_offset_[l], settings_.sizes[l + 1], settings_.sizes[l]);
      GemmTransA(delta, in, dw);
      Eigen::Map<Vector> db(param_grads->data() + bias_offset_[l], settings_.sizes[l + 1]);
      db.noalias() = delta.colwise().sum().transpose();
    }
    if (l == 0 && !input_grad) break;
    Matrix& next = l == 0 ? ws.grad_input : ws.delta[l - 1];
    next.resize(delta.rows(), settings_.sizes[l]);
    Gemm(delta, weight(l), next);
  }
  return ws.grad_input;
}

void Mlp::Serialize(BinaryWriter& out) const {
  out.WriteU32(static_cast<uint32_t>(settings_.sizes.size()));
  for (int size : settings_.sizes) out.WriteI32(size);
  out.WriteI32(static_cast<int32_t>(settings_.hidden));
  out.WriteI32(static_cast<int32_t>(settings_.output));
  out.WriteU64(static_cast<uint64_t>(params_.size()));
  out.WriteFloats(params_.data(), params_.size());
}

Mlp Mlp::Deserialize(BinaryReader& in) {
  MlpSettings settings;
  const uint32_t count = in.ReadU32();
  if (count < 2 || count > 64) {
    throw std::runtime_error(in.context() + ": implausible MLP layer count " + std::to_string(count));
  }
  for (uint32_t i = 0; i < count; ++i) settings.sizes.push_back(in.ReadI32());
  auto read_activation = [&in]() {
    const int32_t code = in.ReadI32();
    if (code < 0 || code > static_cast<int32_t>(Activation::kSilu)) {
      throw std::runtime_error(in.context() + ": unknown activation code " + std::to_string(code));
    }
    return static_cast<Activation>(code);
  };
  settings.hidden = read_activation();
  settings.output = read_activation();
  try {
    settings.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(in.context() + ": " + e.what());
  }
  // check the stored count against the architecture and the bytes present before allocating
  const uint64_t n = in.ReadU64();
  const long long needed = settings.ParameterCount();
  if (n != static_cast<uint64_t>(needed)) {
    throw std::runtime_error(in.context() + ": MLP stores " + std::to_string(n) +
                             " parameters, its architecture needs " + std::to_string(needed));
  }
  if (n * sizeof(float) > in.remaining()) {
    throw std::runtime_error(in.context() + ": truncated: " + std::to_string(n) + " MLP parameters need " +
                             std::to_string(n * sizeof(float)) + " bytes, " + std::to_string(in.remaining()) +
                             " remain");
  }
  Mlp mlp(settings);
  in.ReadFloats(mlp.params_.data(), n);
  if (!mlp.params_.allFinite()) {
    throw std::runtime_error(in.context() + ": MLP parameters are not all finite");
  }
  return mlp;
}

void Mlp::DeserializeParameters(BinaryReader& in, const char* what) {
  const Mlp loaded = Deserialize(in);
  const MlpSettings& saved = loaded.settings();
  if (saved.sizes != settings_.sizes || saved.hidden != settings_.hidden || saved.output != settings_.output) {
    auto sizes = [](const std::vector<int>& v) {
      std::string text;
      for (int n : v) text += (text.empty() ? "" : "-") + std::to_string(n);
      return text;
    };
    throw std::runtime_error(in.context() + ": the saved " + what + " has layers " + sizes(saved.sizes) +
                             " (or other activations), this one " + sizes(settings_.sizes));
  }
  params_ = loaded.params_;
}

namespace {
constexpr char kMlpMagic[9] = "COPACMLP";
constexpr uint32_t kMlpVersion = 1;
}  // namespace

void Mlp::Save(const std::string& path) const {
  BinaryWriter out;
  Serialize(out);
  WriteChecksummedFile(path, kMlpMagic, kMlpVersion, out.bytes());
}

Mlp Mlp::Load(const std::string& path) {
  uint32_t version = 0;
  BinaryReader in(ReadChecksummedFile(path, kMlpMagic, kMlpVersion, &version), "MLP file '" + path + "'");
  Mlp mlp = Deserialize(in);
  in.ExpectEnd();
  return mlp;
}

}  // namespace copac::nn
