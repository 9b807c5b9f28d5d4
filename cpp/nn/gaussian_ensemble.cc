#include "nn/gaussian_ensemble.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "nn/gemm.h"

namespace copac::nn {
namespace {

using Block = Eigen::Block<Matrix, Eigen::Dynamic, Eigen::Dynamic, true>;  // whole rows

// f(z) over a block (in place into a, which may alias nothing but itself)
void Activate(Activation f, const Block& z, Block a) {
  switch (f) {
    case Activation::kIdentity: a = z; break;
    case Activation::kRelu: a = z.cwiseMax(0.0f); break;
    case Activation::kTanh: a = z.array().tanh(); break;
    case Activation::kSilu: a = z.array() / (1.0f + (-z.array()).exp()); break;
  }
}

// grad *= f'(z), with a = f(z)
void TimesDerivative(Activation f, const Block& z, const Block& a, Block grad) {
  switch (f) {
    case Activation::kIdentity: break;
    case Activation::kRelu: grad = (a.array() > 0.0f).select(grad, 0.0f); break;
    case Activation::kTanh: grad.array() *= 1.0f - a.array().square(); break;
    case Activation::kSilu: {
      // silu'(z) = s(z) (1 + z (1 - s(z))), s the logistic function
      const auto s = 1.0f / (1.0f + (-z.array()).exp());
      grad.array() *= s * (1.0f + z.array() * (1.0f - s));
      break;
    }
  }
}

inline float Softplus(float x) { return std::fmax(x, 0.0f) + std::log1p(std::exp(-std::fabs(x))); }
inline float Sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

void GaussianEnsembleSettings::Validate() const {
  const FieldCheck check("GaussianEnsembleSettings");
  check.Require(members >= 1, "members", ">= 1", members);
  check.Require(input_size >= 1, "input_size", ">= 1", input_size);
  check.Require(output_size >= 1, "output_size", ">= 1", output_size);
  check.RequireWidths("hidden", hidden);
  check.Require(std::isfinite(init_max_logvar) && std::isfinite(init_min_logvar) && init_min_logvar < init_max_logvar,
                "init_min_logvar", "finite and below init_max_logvar (" + FieldCheck::Format(init_max_logvar) + ")",
                init_min_logvar);
  check.Require(std::isfinite(bound_weight) && bound_weight >= 0, "bound_weight", ">= 0", bound_weight);
}

GaussianEnsemble::GaussianEnsemble(GaussianEnsembleSettings settings)
    : settings_((settings.Validate(), std::move(settings))) {
  sizes_.push_back(settings_.input_size);
  for (int h : settings_.hidden) sizes_.push_back(h);
  sizes_.push_back(2 * settings_.output_size);
  long offset = 0;
  for (int l = 0; l < num_layers(); ++l) {
    layer_offset_.push_back(offset);
    member_stride_.push_back(static_cast<long>(sizes_[l + 1]) * sizes_[l] + sizes_[l + 1]);
    offset += member_stride_[l] * settings_.members;
  }
  bounds_offset_ = offset;
  params_ = Vector::Zero(offset + 2 * settings_.output_size);
  grads_ = Vector::Zero(params_.size());
  max_logvar().setConstant(settings_.init_max_logvar);
  min_logvar().setConstant(settings_.init_min_logvar);
  input_mean_ = RowVector::Zero(settings_.input_size);
  input_inv_std_ = RowVector::Ones(settings_.input_size);
}

void GaussianEnsemble::Init(std::mt19937_64& rng) {
  for (int e = 0; e < members(); ++e) {
    for (int l = 0; l < num_layers(); ++l) {
      const float bound = 1.0f / std::sqrt(static_cast<float>(sizes_[l]));
      std::uniform_real_distribution<float> u(-bound, bound);
      auto w = weight(e, l);
      for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = u(rng);
      auto b = bias(e, l);
      for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = u(rng);
    }
  }
  max_logvar().setConstant(settings_.init_max_logvar);
  min_logvar().setConstant(settings_.init_min_logvar);
}

void GaussianEnsemble::SetInputNormalisation(const Eigen::Ref<const RowVector>& mean,
                                             const Eigen::Ref<const RowVector>& std) {
  if (mean.size() != input_size() || std.size() != input_size()) {
    throw std::invalid_argument("GaussianEnsemble::SetInputNormalisation expects " + std::to_string(input_size()) +
                                " means and deviations, got " + std::to_string(mean.size()) + " and " +
                                std::to_string(std.size()));
  }
  input_mean_ = mean;
  for (int j = 0; j < input_size(); ++j) input_inv_std_[j] = std[j] < 1e-12f ? 1.0f : 1.0f / std[j];
}

Eigen::Map<Matrix> GaussianEnsemble::weight(int member, int layer) {
  return {params_.data() + WeightOffset(member, layer), sizes_[layer + 1], sizes_[layer]};
}
Eigen::Map<const Matrix> GaussianEnsemble::weight(int member, int layer) const {
  return {params_.data() + WeightOffset(member, layer), sizes_[layer + 1], sizes_[layer]};
}
Eigen::Map<Vector> GaussianEnsemble::bias(int member, int layer) {
  return {params_.data() + WeightOffset(member, layer) + static_cast<long>(sizes_[layer + 1]) * sizes_[layer],
          sizes_[layer + 1]};
}
Eigen::Map<const Vector> GaussianEnsemble::bias(int member, int layer) const {
  return {params_.data() + WeightOffset(member, layer) + static_cast<long>(sizes_[layer + 1]) * sizes_[layer],
          sizes_[layer + 1]};
}

double GaussianEnsemble::MacsPerRow() const {
  double macs = 0;
  for (int l = 0; l < num_layers(); ++l) macs += static_cast<double>(sizes_[l]) * sizes_[l + 1];
  return macs;
}

void GaussianEnsemble::Reserve(EnsembleWorkspace& ws, int capacity) const {
  const int d = output_size();
  ws.input.resize(capacity, input_size());
  ws.z.resize(num_layers());
  ws.a.resize(num_layers());
  ws.delta.resize(num_layers());
  for (int l = 0; l < num_layers(); ++l) {
    ws.z[l].resize(capacity, sizes_[l + 1]);
    ws.a[l].resize(capacity, sizes_[l + 1]);
    ws.delta[l].resize(capacity, sizes_[l + 1]);
  }
  ws.mean.resize(capacity, d);
  ws.logvar.resize(capacity, d);
  ws.dlogvar_draw.resize(capacity, d);
  ws.dlogvar_dmax.resize(capacity, d);
  ws.dlogvar_dmin.resize(capacity, d);
  ws.offsets.assign(members() + 1, 0);
  ws.rows = 0;
}

void GaussianEnsemble::CheckOffsets(const std::vector<int>& offsets, const EnsembleWorkspace& ws) const {
  bool ok = static_cast<int>(offsets.size()) == members() + 1 && offsets[0] == 0;
  for (int e = 0; ok && e < members(); ++e) ok = offsets[e] <= offsets[e + 1];
  if (!ok) {
    throw std::invalid_argument("GaussianEnsemble: offsets should be " + std::to_string(members() + 1) +
                                " ascending row indices from 0");
  }
  if (offsets.back() > ws.input.rows()) {
    throw std::invalid_argument("GaussianEnsemble: " + std::to_string(offsets.back()) +
                                " rows exceed the workspace's " + std::to_string(ws.input.rows()) + " (call Reserve)");
  }
}

void GaussianEnsemble::Forward(const Eigen::Ref<const Matrix>& x, const std::vector<int>& offsets,
                               EnsembleWorkspace& ws) const {
  CheckOffsets(offsets, ws);
  const int n = offsets.back();
  if (x.rows() < n || x.cols() != input_size()) {
    throw std::invalid_argument("GaussianEnsemble::Forward expects at least " + std::to_string(n) + " x " +
                                std::to_string(input_size()) + " inputs, got " + std::to_string(x.rows()) + " x " +
                                std::to_string(x.cols()));
  }
  for (int e = 0; e <= members(); ++e) ws.offsets[e] = offsets[e];
  ws.rows = n;
  ws.input.topRows(n).array() = (x.topRows(n).rowwise() - input_mean_).array().rowwise() * input_inv_std_.array();
  for (int l = 0; l < num_layers(); ++l) {
    const Matrix& in = l == 0 ? ws.input : ws.a[l - 1];
    for (int e = 0; e < members(); ++e) {
      const int rows = offsets[e + 1] - offsets[e];
      if (rows == 0) continue;
      auto z = ws.z[l].middleRows(offsets[e], rows);
      GemmTransB(in.middleRows(offsets[e], rows), weight(e, l), z);
      z.rowwise() += bias(e, l).transpose();
    }
    const Activation f = l == num_layers() - 1 ? Activation::kIdentity : settings_.hidden_activation;
    Activate(f, ws.z[l].topRows(n), ws.a[l].topRows(n));
  }
  // mean, and the log-variance soft-clamped into (min_lv, max_lv), with the derivatives backward needs
  const int d = output_size();
  const Matrix& raw = ws.a.back();
  ws.mean.topRows(n) = raw.block(0, 0, n, d);
  const float* max_lv = params_.data() + bounds_offset_;
  const float* min_lv = max_lv + d;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) {
      const float r = raw(i, d + j);
      const float upper = max_lv[j] - Softplus(max_lv[j] - r);
      const float lv = min_lv[j] + Softplus(upper - min_lv[j]);
      const float s_upper = Sigmoid(max_lv[j] - r);      // d upper / d r
      const float s_lower = Sigmoid(upper - min_lv[j]);  // d lv / d upper
      ws.logvar(i, j) = lv;
      ws.dlogvar_draw(i, j) = s_lower * s_upper;
      ws.dlogvar_dmax(i, j) = s_lower * (1.0f - s_upper);
      ws.dlogvar_dmin(i, j) = 1.0f - s_lower;
    }
  }
}

double GaussianEnsemble::GroupMse(const Eigen::Ref<const Matrix>& y, const EnsembleWorkspace& ws, int e) const {
  const int begin = ws.offsets[e], rows = ws.offsets[e + 1] - begin;
  if (rows == 0) return 0.0;
  const double sum = (ws.mean.middleRows(begin, rows) - y.middleRows(begin, rows)).squaredNorm();
  return sum / (static_cast<double>(rows) * output_size());
}

double GaussianEnsemble::NllLoss(const Eigen::Ref<const Matrix>& y, EnsembleWorkspace& ws, bool backward) {
  const int d = output_size(), n = ws.rows;
  if (y.rows() < n || y.cols() != d) {
    throw std::invalid_argument("GaussianEnsemble::NllLoss expects at least " + std::to_string(n) + " x " +
                                std::to_string(d) + " targets, got " + std::to_string(y.rows()) + " x " +
                                std::to_string(y.cols()));
  }
  const float w = settings_.bound_weight;
  double loss = w * (static_cast<double>(max_logvar().sum()) - min_logvar().sum());
  if (backward) grads_.setZero();
  float* g_max = grads_.data() + bounds_offset_;
  float* g_min = g_max + d;
  Matrix& top = ws.delta.back();  // dL/d raw output: [d mean, d raw log-variance]
  for (int e = 0; e < members(); ++e) {
    const int begin = ws.offsets[e], rows = ws.offsets[e + 1] - begin;
    if (rows == 0) continue;
    const float scale = 1.0f / (static_cast<float>(rows) * d);
    double member_loss = 0.0;
    for (int i = begin; i < begin + rows; ++i) {
      for (int j = 0; j < d; ++j) {
        const float err = ws.mean(i, j) - y(i, j), inv_var = std::exp(-ws.logvar(i, j));
        member_loss += static_cast<double>(err * err * inv_var + ws.logvar(i, j));
        if (!backward) continue;
        top(i, j) = 2.0f * err * inv_var * scale;
        const float dlv = (1.0f - err * err * inv_var) * scale;
        top(i, d + j) = dlv * ws.dlogvar_draw(i, j);
        g_max[j] += dlv * ws.dlogvar_dmax(i, j);
        g_min[j] += dlv * ws.dlogvar_dmin(i, j);
      }
    }
    loss += member_loss * scale;
  }
  if (!backward) return loss;
  for (int j = 0; j < d; ++j) {
    g_max[j] += w;
    g_min[j] -= w;
  }
  for (int l = num_layers() - 1; l >= 0; --l) {
    const Matrix& in = l == 0 ? ws.input : ws.a[l - 1];
    for (int e = 0; e < members(); ++e) {
      const int begin = ws.offsets[e], rows = ws.offsets[e + 1] - begin;
      if (rows == 0) continue;
      const auto delta = ws.delta[l].middleRows(begin, rows);
      const long w_off = WeightOffset(e, l);
      Eigen::Map<Matrix> g_w(grads_.data() + w_off, sizes_[l + 1], sizes_[l]);
      Eigen::Map<RowVector> g_b(grads_.data() + w_off + g_w.size(), sizes_[l + 1]);
      GemmTransA(delta, in.middleRows(begin, rows), g_w);
      g_b = delta.colwise().sum();
      if (l > 0) {
        auto below = ws.delta[l - 1].middleRows(begin, rows);  // dL/da of the layer below
        Gemm(delta, weight(e, l), below);
      }
    }
    if (l > 0) {
      TimesDerivative(settings_.hidden_activation, ws.z[l - 1].topRows(n), ws.a[l - 1].topRows(n),
                      ws.delta[l - 1].topRows(n));
    }
  }
  return loss;
}

}  // namespace copac::nn
