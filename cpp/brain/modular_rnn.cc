#include "brain/modular_rnn.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>

#include "brain/lesion.h"
#include "nn/gemm.h"
#include "base/random.h"

namespace copac::brain {

Module ParseModule(const std::string& name) {
  if (name == "M1") return Module::kM1;
  if (name == "F5") return Module::kF5;
  if (name == "AIP") return Module::kAip;
  throw std::invalid_argument("unknown module '" + name + "' (expected M1, F5 or AIP)");
}

void ModularRnnSettings::Validate() const {
  const FieldCheck check("ModularRnnSettings");
  check.Require(units_per_module >= 1, "units_per_module", ">= 1", units_per_module);
  check.Require(alpha > 0 && alpha <= 1, "alpha", "in (0, 1]", alpha);
  check.Require(inter_density >= 0 && inter_density <= 1, "inter_density", "in [0, 1]", inter_density);
  check.RequireWidths("head_hidden", head_hidden);
}

ModularRnn::ModularRnn(int obs_dim, int act_dim, ModularRnnSettings settings)
    : obs_dim_(obs_dim),
      act_dim_(act_dim),
      n_total_(3 * settings.units_per_module),
      settings_((settings.Validate(), std::move(settings))),
      i_offset_(n_total_ * n_total_),
      b_offset_(n_total_ * n_total_ + n_total_ * obs_dim),
      theta_(nn::Vector::Zero(n_total_ * n_total_ + n_total_ * obs_dim + n_total_)),
      head_(nn::StackedMlp(settings_.units_per_module, settings_.head_hidden, act_dim, nn::Activation::kRelu,
                           nn::Activation::kTanh)),
      adam_rnn_(nn::AdamSettings{1e-3f}, theta_.size()),
      adam_head_(nn::AdamSettings{1e-3f}, head_.parameters().size()) {
  if (obs_dim < 1 || act_dim < 1) throw std::invalid_argument("ModularRnn needs obs_dim and act_dim >= 1");
  const int n = settings_.units_per_module;
  copac::Rng rng(settings_.seed);
  // topology: dense within modules, a seeded fraction of each AIP<->F5 and F5<->M1 block
  topology_ = nn::Matrix::Zero(n_total_, n_total_);
  for (int m = 0; m < 3; ++m) topology_.block(m * n, m * n, n, n).setOnes();
  const int per_block = LesionCount(settings_.inter_density, n * n);
  const Module pairs[4][2] = {
      {Module::kAip, Module::kF5}, {Module::kF5, Module::kAip}, {Module::kF5, Module::kM1}, {Module::kM1, Module::kF5}};
  for (const auto& pair : pairs) {
    const std::vector<int> order = SeededPermutation(n * n, rng());
    for (int e = 0; e < per_block; ++e) {
      const int row = order[e] / n, col = order[e] % n;  // row: target unit, col: source unit
      topology_(ModuleBegin(pair[1]) + row, ModuleBegin(pair[0]) + col) = 1.0f;
    }
  }
  mask_ = topology_;
  // weights: N(0, 1.2^2 / n) within modules, N(0, 1 / n) between, I ~ N(0, 1 / n_in), b ~ U(-1, 1)
  std::vector<float> normal(static_cast<size_t>(n_total_) * n_total_);
  copac::FillStandardNormal(rng, normal.data(), static_cast<long>(normal.size()));
  auto j = J();
  for (int r = 0; r < n_total_; ++r) {
    for (int c = 0; c < n_total_; ++c) {
      if (topology_(r, c) == 0.0f) continue;
      const float scale = (r / n == c / n) ? 1.2f / std::sqrt(float(n)) : 1.0f / std::sqrt(float(n));
      j(r, c) = scale * normal[static_cast<size_t>(r) * n_total_ + c];
    }
  }
  input_mask_ = nn::Matrix::Zero(n_total_, obs_dim_);
  input_mask_.middleRows(ModuleBegin(settings_.input_module), n).setOnes();
  std::vector<float> in_normal(static_cast<size_t>(n_total_) * obs_dim_);
  copac::FillStandardNormal(rng, in_normal.data(), static_cast<long>(in_normal.size()));
  auto input = I();
  for (int r = 0; r < n_total_; ++r) {
    for (int c = 0; c < obs_dim_; ++c) {
      input(r, c) = input_mask_(r, c) * in_normal[static_cast<size_t>(r) * obs_dim_ + c] / std::sqrt(float(obs_dim_));
    }
  }
  auto bias_vec = b();
  for (int r = 0; r < n_total_; ++r) bias_vec[r] = 2.0f * copac::UniformFloat(rng) - 1.0f;
  x0_ = Eigen::VectorXf::Zero(n_total_);
  unit_mask_ = Eigen::VectorXf::Ones(n_total_);
  std::mt19937_64 head_rng(rng());
  head_.InitUniform(head_rng);
  grad_rnn_ = nn::Vector::Zero(theta_.size());
  u_.resize(obs_dim_);
  pre_.resize(n_total_);
  m1_row_.resize(1, n);
  RefreshEffective();
}

void ModularRnn::RefreshEffective() { j_eff_ = J().cwiseProduct(mask_); }

void ModularRnn::ResetState(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r) const {
  x = x0_.cwiseProduct(unit_mask_);
  r = x.array().tanh().cwiseMax(0.0f).matrix();
}

void ModularRnn::Step(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r, const double* u,
                      const Eigen::Ref<const Eigen::VectorXf>& s_m1, double* action) {
  const int n = settings_.units_per_module;
  const float alpha = static_cast<float>(settings_.alpha);
  for (int i = 0; i < obs_dim_; ++i) u_[i] = static_cast<float>(u[i]);
  pre_.noalias() = j_eff_ * r;
  pre_.noalias() += input_weights() * u_;
  pre_ += bias();
  pre_.head(n) += s_m1;
  x = (1.0f - alpha) * x + alpha * pre_;
  x = x.cwiseProduct(unit_mask_);  // after the stimulation: a silenced unit stays silent
  r = x.array().tanh().cwiseMax(0.0f).matrix();
  m1_row_ = r.head(n).transpose();
  const nn::Matrix& y = head_.Forward(m1_row_, act_ws_);
  for (int j = 0; j < act_dim_; ++j) action[j] = y(0, j);
}

void ModularRnn::SilenceFraction(Module module, double p, uint64_t seed) {
  const int n = settings_.units_per_module;
  const int count = LesionCount(p, n);
  const std::vector<int> order = SeededPermutation(n, seed);
  for (int k = 0; k < count; ++k) unit_mask_[ModuleBegin(module) + order[k]] = 0.0f;
}

void ModularRnn::SilenceRange(Module module, int begin, int end) {
  const int n = settings_.units_per_module;
  if (begin < 0 || end > n || begin > end) {
    throw std::invalid_argument("SilenceRange [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") is not inside a module of " + std::to_string(n) + " units");
  }
  for (int k = begin; k < end; ++k) unit_mask_[ModuleBegin(module) + k] = 0.0f;
}

void ModularRnn::CutF5M1() {
  const int n = settings_.units_per_module;
  mask_.block(ModuleBegin(Module::kM1), ModuleBegin(Module::kF5), n, n).setZero();
  mask_.block(ModuleBegin(Module::kF5), ModuleBegin(Module::kM1), n, n).setZero();
  RefreshEffective();
}

void ModularRnn::LesionBlock(Module from, Module to, double p, uint64_t seed) {
  const int n = settings_.units_per_module;
  std::vector<int> present;  // row-major indices of the block's existing connections
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (topology_(ModuleBegin(to) + r, ModuleBegin(from) + c) != 0.0f) present.push_back(r * n + c);
    }
  }
  const int count = LesionCount(p, static_cast<int>(present.size()));
  const std::vector<int> order = SeededPermutation(static_cast<int>(present.size()), seed);
  for (int k = 0; k < count; ++k) {
    const int e = present[order[k]];
    mask_(ModuleBegin(to) + e / n, ModuleBegin(from) + e % n) = 0.0f;
  }
  RefreshEffective();
}

double ModularRnn::TrainSequences(const Eigen::Ref<const nn::Matrix>& obs, const Eigen::Ref<const nn::Matrix>& targets,
                                  int steps, bool adam) {
  const int batch = static_cast<int>(obs.rows()), n = settings_.units_per_module;
  if (steps < 1 || obs.cols() != static_cast<long>(steps) * obs_dim_ || targets.rows() != batch ||
      targets.cols() != static_cast<long>(steps) * act_dim_) {
    throw std::invalid_argument("TrainSequences expects obs B x (T * " + std::to_string(obs_dim_) +
                                ") and targets B x (T * " + std::to_string(act_dim_) +
                                ") with T = " + std::to_string(steps));
  }
  if (!obs.allFinite() || !targets.allFinite()) throw std::invalid_argument("TrainSequences: non-finite data");
  const float alpha = static_cast<float>(settings_.alpha);
  xs_.resize(steps + 1);
  rs_.resize(steps + 1);
  // forward through time from the initial state
  xs_[0] = x0_.cwiseProduct(unit_mask_).transpose().replicate(batch, 1);
  rs_[0] = xs_[0].array().tanh().cwiseMax(0.0f).matrix();
  for (int t = 0; t < steps; ++t) {
    nn::Matrix& z = xs_[t + 1];
    z.resize(batch, n_total_);
    nn::GemmTransB(rs_[t], j_eff_, z);
    pre_ = bias();
    z.rowwise() += pre_.transpose();
    scratch_i_.resize(batch, n_total_);
    nn::GemmTransB(obs.middleCols(static_cast<long>(t) * obs_dim_, obs_dim_), input_weights(), scratch_i_);
    z = (1.0f - alpha) * xs_[t] + alpha * (z + scratch_i_);
    z.array().rowwise() *= unit_mask_.transpose().array();
    rs_[t + 1] = z.array().tanh().cwiseMax(0.0f).matrix();
  }
  // the head on every step's M1 rates at once (row t * B + b)
  m1_rates_.resize(static_cast<long>(steps) * batch, n);
  nn::Matrix target_rows(static_cast<long>(steps) * batch, act_dim_);
  for (int t = 0; t < steps; ++t) {
    m1_rates_.middleRows(static_cast<long>(t) * batch, batch) = rs_[t + 1].leftCols(n);
    target_rows.middleRows(static_cast<long>(t) * batch, batch) =
        targets.middleCols(static_cast<long>(t) * act_dim_, act_dim_);
  }
  const nn::Matrix& y = head_.Forward(m1_rates_, head_ws_);
  const double count = static_cast<double>(y.size());
  head_grad_ = y - target_rows;
  const double loss = head_grad_.squaredNorm() / count;
  head_grad_ *= static_cast<float>(2.0 / count);
  const nn::Matrix& d_m1 = head_.Backward(head_grad_, head_ws_);

  // backward through time
  auto dj = Eigen::Map<nn::Matrix>(grad_rnn_.data(), n_total_, n_total_);
  auto di = Eigen::Map<nn::Matrix>(grad_rnn_.data() + i_offset_, n_total_, obs_dim_);
  auto db = Eigen::Map<Eigen::VectorXf>(grad_rnn_.data() + b_offset_, n_total_);
  dj.setZero();
  di.setZero();
  db.setZero();
  carry_r_ = nn::Matrix::Zero(batch, n_total_);
  carry_x_ = nn::Matrix::Zero(batch, n_total_);
  for (int t = steps - 1; t >= 0; --t) {
    // dL/dr_{t+1}: the head's gradient on M1 plus what r_{t+1} did through step t+2
    dz_ = carry_r_;
    dz_.leftCols(n) += d_m1.middleRows(static_cast<long>(t) * batch, batch);
    // dL/dx_{t+1} = dL/dr .* f'(x) + (1 - alpha) dL/dz_{t+2}; f'(x) = 1 - r^2 where r > 0
    const nn::Matrix& r = rs_[t + 1];
    dz_ = (r.array() > 0.0f).select(dz_.array() * (1.0f - r.array().square()), 0.0f).matrix() + carry_x_;
    dz_.array().rowwise() *= unit_mask_.transpose().array();  // dL/dz_{t+1}
    scratch_j_.resize(n_total_, n_total_);
    nn::GemmTransA(dz_, rs_[t], scratch_j_);
    dj += alpha * scratch_j_;
    scratch_in_.resize(n_total_, obs_dim_);
    nn::GemmTransA(dz_, obs.middleCols(static_cast<long>(t) * obs_dim_, obs_dim_), scratch_in_);
    di += alpha * scratch_in_;
    db += alpha * dz_.colwise().sum().transpose();
    carry_r_.noalias() = alpha * dz_ * j_eff_;
    carry_x_ = (1.0f - alpha) * dz_;
  }
  // gradients only where connections exist: the anatomy stays as it is
  dj.array() *= mask_.array();
  di.array() *= input_mask_.array();
  if (adam) {
    adam_rnn_.Step(theta_, grad_rnn_);
    adam_head_.Step(head_.parameters(), head_.gradients());
    RefreshEffective();
  }
  return loss;
}

nn::Vector ModularRnn::Gradients() const {
  nn::Vector g(grad_rnn_.size() + head_.gradients().size());
  g << grad_rnn_, head_.gradients();
  return g;
}

nn::Vector ModularRnn::Parameters() const {
  nn::Vector p(theta_.size() + head_.parameters().size());
  p << theta_, head_.parameters();
  return p;
}

void ModularRnn::SetParameters(const Eigen::Ref<const nn::Vector>& values) {
  if (values.size() != theta_.size() + head_.parameters().size()) {
    throw std::invalid_argument("ModularRnn parameters should have size " +
                                std::to_string(theta_.size() + head_.parameters().size()));
  }
  theta_ = values.head(theta_.size());
  head_.SetParameters(values.tail(head_.parameters().size()));
  RefreshEffective();
}

void ModularRnn::SetLearningRate(float lr) {
  adam_rnn_.set_lr(lr);
  adam_head_.set_lr(lr);
}

void ModularRnn::Serialize(nn::BinaryWriter& out) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(act_dim_);
  out.WriteI32(settings_.units_per_module);
  out.WriteF64(settings_.alpha);
  out.WriteF64(settings_.inter_density);
  out.WriteI32(static_cast<int32_t>(settings_.input_module));
  out.WriteU32(static_cast<uint32_t>(settings_.head_hidden.size()));
  for (int h : settings_.head_hidden) out.WriteI32(h);
  out.WriteU64(settings_.seed);
  out.WriteFloats(topology_.data(), topology_.size());
  out.WriteFloats(mask_.data(), mask_.size());
  out.WriteFloats(theta_.data(), theta_.size());
  out.WriteFloats(x0_.data(), x0_.size());
  out.WriteFloats(unit_mask_.data(), unit_mask_.size());
  head_.Serialize(out);
}

ModularRnn ModularRnn::Deserialize(nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), act_dim = in.ReadI32();
  ModularRnnSettings s;
  s.units_per_module = in.ReadI32();
  s.alpha = in.ReadF64();
  s.inter_density = in.ReadF64();
  const int module = in.ReadI32();
  if (module < 0 || module > 2) throw std::runtime_error(in.context() + ": bad input module");
  s.input_module = static_cast<Module>(module);
  const uint32_t layers = in.ReadU32();
  if (layers > 16) throw std::runtime_error(in.context() + ": implausible head depth");
  s.head_hidden.clear();
  for (uint32_t i = 0; i < layers; ++i) s.head_hidden.push_back(in.ReadI32());
  s.seed = in.ReadU64();
  // every size is bounded and the arrays they imply checked against the bytes present before
  // anything is allocated
  auto check = [&in](bool ok, const char* field, const std::string& bound, double value) {
    if (!ok) {
      throw std::runtime_error(in.context() + ": " + field + " should be " + bound + ", got " + std::to_string(value));
    }
  };
  check(obs_dim >= 1 && obs_dim <= 4096, "obs_dim", "in [1, 4096]", obs_dim);
  check(act_dim >= 1 && act_dim <= 4096, "act_dim", "in [1, 4096]", act_dim);
  check(s.units_per_module >= 1 && s.units_per_module <= 1024, "units_per_module", "in [1, 1024]", s.units_per_module);
  check(s.alpha > 0 && s.alpha <= 1, "alpha", "in (0, 1]", s.alpha);
  check(s.inter_density >= 0 && s.inter_density <= 1, "inter_density", "in [0, 1]", s.inter_density);
  check(layers >= 1, "the head's hidden layer count", ">= 1", layers);
  for (int h : s.head_hidden) check(h >= 1 && h <= 4096, "a head hidden width", "in [1, 4096]", h);
  const long long units = 3LL * s.units_per_module;
  const long long floats = 2 * units * units + (units * units + units * obs_dim + units) + 2 * units;
  // the head too: the constructor below allocates and initialises a head of these widths and its
  // Adam moments, up to nn's 2^27 parameters (1.5 GB with the moments) for a header of 100 bytes,
  // so its record (widths, activations, count, parameters) must be present as well
  const nn::MlpSettings head_shape =
      nn::StackedMlp(s.units_per_module, s.head_hidden, act_dim, nn::Activation::kRelu, nn::Activation::kTanh);
  const long long head_floats = head_shape.ParameterCount();
  check(head_floats <= nn::kMaxMlpParameters, "the head's parameter count",
        "at most " + std::to_string(nn::kMaxMlpParameters), static_cast<double>(head_floats));
  const unsigned long long head_bytes = 4 + 4ULL * head_shape.sizes.size() + 4 + 4 + 8 + 4ULL * head_floats;
  const unsigned long long needed = static_cast<unsigned long long>(floats) * sizeof(float) + head_bytes;
  if (needed > in.remaining()) {
    throw std::runtime_error(in.context() + ": truncated: a modular RNN of " + std::to_string(units) +
                             " units and a head of " + std::to_string(head_floats) + " parameters needs " +
                             std::to_string(needed) + " bytes of weights, " + std::to_string(in.remaining()) +
                             " remain");
  }
  ModularRnn rnn(obs_dim, act_dim, s);
  in.ReadFloats(rnn.topology_.data(), rnn.topology_.size());
  in.ReadFloats(rnn.mask_.data(), rnn.mask_.size());
  in.ReadFloats(rnn.theta_.data(), rnn.theta_.size());
  in.ReadFloats(rnn.x0_.data(), rnn.x0_.size());
  in.ReadFloats(rnn.unit_mask_.data(), rnn.unit_mask_.size());
  auto binary = [](const auto& m) { return ((m.array() == 0.0f) || (m.array() == 1.0f)).all(); };
  if (!binary(rnn.topology_) || !binary(rnn.mask_) || !binary(rnn.unit_mask_)) {
    throw std::runtime_error(in.context() + ": a connection or unit mask holds a value other than 0 or 1");
  }
  if (!(rnn.mask_.array() <= rnn.topology_.array()).all()) {
    throw std::runtime_error(in.context() + ": the connection mask allows connections the topology does not have");
  }
  if (!rnn.theta_.allFinite() || !rnn.x0_.allFinite()) {
    throw std::runtime_error(in.context() + ": the recurrent weights or the initial state are not finite");
  }
  nn::Mlp head = nn::Mlp::Deserialize(in);
  if (head.settings().sizes != rnn.head_.settings().sizes) {
    throw std::runtime_error(in.context() + ": head sizes differ from the settings");
  }
  rnn.head_.SetParameters(head.parameters());
  rnn.RefreshEffective();
  return rnn;
}

namespace {
constexpr char kRnnMagic[9] = "COPACRNN";
}  // namespace

void ModularRnn::Save(const std::string& path) const {
  nn::BinaryWriter out;
  Serialize(out);
  nn::WriteChecksummedFile(path, kRnnMagic, 1, out.bytes());
}

ModularRnn ModularRnn::Load(const std::string& path) {
  uint32_t version = 0;
  nn::BinaryReader in(nn::ReadChecksummedFile(path, kRnnMagic, 1, &version), "modular RNN file '" + path + "'");
  ModularRnn rnn = Deserialize(in);
  in.ExpectEnd();
  return rnn;
}

}  // namespace copac::brain
