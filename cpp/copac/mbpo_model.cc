#include "copac/mbpo_model.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace copac {
namespace {

nn::GaussianEnsembleSettings EnsembleShape(int obs_dim, int act_dim, const MbpoModelSettings& s) {
  nn::GaussianEnsembleSettings e;
  e.members = s.members;
  e.input_size = obs_dim + act_dim;
  e.output_size = obs_dim + 1;
  e.hidden = s.hidden;
  e.hidden_activation = nn::Activation::kSilu;
  return e;
}

int CheckedDim(int dim, const char* name) {
  if (dim < 1)
    throw std::invalid_argument(std::string("MbpoModel: ") + name + " should be >= 1, got " + std::to_string(dim));
  return dim;
}

}  // namespace

void MbpoModelSettings::Validate() const {
  const FieldCheck check("MbpoModelSettings");
  check.Require(members >= 1 && members <= 64, "members", "in [1, 64]", members);
  check.Require(elites >= 1 && elites <= members, "elites", "in [1, members = " + std::to_string(members) + "]",
                elites);
  check.RequireWidths("hidden", hidden);
  check.Require(std::isfinite(lr) && lr > 0, "lr", "positive and finite", lr);
  check.Require(std::isfinite(weight_decay) && weight_decay >= 0, "weight_decay", ">= 0", weight_decay);
  check.Require(batch_size >= 1, "batch_size", ">= 1", batch_size);
  check.Require(holdout_ratio > 0 && holdout_ratio < 1, "holdout_ratio", "in (0, 1)", holdout_ratio);
  check.Require(patience >= 1, "patience", ">= 1", patience);
  check.Require(std::isfinite(improvement_threshold) && improvement_threshold >= 0, "improvement_threshold", ">= 0",
                improvement_threshold);
  check.Require(max_epochs >= 1, "max_epochs", ">= 1", max_epochs);
}

MbpoModel::MbpoModel(int obs_dim, int act_dim, long capacity, MbpoModelSettings settings, uint64_t seed)
    : settings_((settings.Validate(), std::move(settings))),
      obs_dim_(CheckedDim(obs_dim, "obs_dim")),
      act_dim_(CheckedDim(act_dim, "act_dim")),
      capacity_(capacity),
      ensemble_(EnsembleShape(obs_dim, act_dim, settings_)),
      adam_(nn::AdamSettings{settings_.lr, 0.9f, 0.999f, 1e-8f, settings_.weight_decay}, ensemble_.parameters().size()),
      rng_(seed) {
  if (capacity < 5) throw std::invalid_argument("MbpoModel: capacity should be >= 5, got " + std::to_string(capacity));
  std::mt19937_64 init(rng_());
  ensemble_.Init(init);
  const int m = settings_.members, b = settings_.batch_size;
  inputs_.resize(capacity, obs_dim + act_dim);
  targets_.resize(capacity, obs_dim + 1);
  perm_.resize(capacity);
  boot_.assign(m, std::vector<long>(capacity));
  offsets_.assign(m + 1, 0);
  batch_x_.resize(static_cast<long>(m) * b, obs_dim + act_dim);
  batch_y_.resize(static_cast<long>(m) * b, obs_dim + 1);
  ensemble_.Reserve(ws_, m * b);
  snapshot_.resize(ensemble_.parameters().size());
  best_mse_.assign(m, 0.0);
  mse_.assign(m, 0.0);
  for (int e = 0; e < settings_.elites; ++e) elites_.push_back(e);
  norm_mean_.setZero(obs_dim + act_dim);  // set by every fit; defined before for checkpoints
  norm_std_.setOnes(obs_dim + act_dim);
}

void MbpoModel::Add(const double* obs, const double* action, double reward, const double* next_obs) {
  bool finite = std::isfinite(reward);
  for (int j = 0; j < obs_dim_; ++j) finite = finite && std::isfinite(obs[j]) && std::isfinite(next_obs[j]);
  for (int j = 0; j < act_dim_; ++j) finite = finite && std::isfinite(action[j]);
  if (!finite) throw std::invalid_argument("MbpoModel::Add: a non-finite observation, action or reward; not stored");
  for (int j = 0; j < obs_dim_; ++j) {
    inputs_(next_, j) = static_cast<float>(obs[j]);
    targets_(next_, j) = static_cast<float>(next_obs[j] - obs[j]);
  }
  for (int j = 0; j < act_dim_; ++j) inputs_(next_, obs_dim_ + j) = static_cast<float>(action[j]);
  targets_(next_, obs_dim_) = static_cast<float>(reward);
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
}

void MbpoModel::Serialize(nn::BinaryWriter& out) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(act_dim_);
  out.WriteI32(settings_.members);
  out.WriteU64(static_cast<uint64_t>(capacity_));
  out.WriteU64(static_cast<uint64_t>(size_));
  out.WriteU64(static_cast<uint64_t>(next_));
  // rows fill from 0 and wrap at capacity, so the first size_ rows are the stored ones
  out.WriteFloats(inputs_.data(), static_cast<size_t>(size_ * inputs_.cols()));
  out.WriteFloats(targets_.data(), static_cast<size_t>(size_ * targets_.cols()));
  out.WriteU64(static_cast<uint64_t>(ensemble_.parameters().size()));
  out.WriteFloats(ensemble_.parameters().data(), ensemble_.parameters().size());
  out.WriteFloats(norm_mean_.data(), norm_mean_.size());
  out.WriteFloats(norm_std_.data(), norm_std_.size());
  adam_.Serialize(out);
  out.WriteString(SaveRng(rng_));
  out.WriteU64(static_cast<uint64_t>(fits_));
  for (int e : elites_) out.WriteI32(e);
  out.WriteDoubles(best_mse_.data(), best_mse_.size());
  out.WriteI32(last_fit_.epochs);
  out.WriteF64(last_fit_.train_loss);
  out.WriteF64(last_fit_.holdout_mse);
  out.WriteI32(last_fit_.train_rows);
  out.WriteI32(last_fit_.holdout_rows);
}

void MbpoModel::Deserialize(nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), act_dim = in.ReadI32(), members = in.ReadI32();
  const uint64_t capacity = in.ReadU64(), size = in.ReadU64(), next = in.ReadU64();
  const std::string& where = in.context();
  if (obs_dim != obs_dim_ || act_dim != act_dim_ || members != settings_.members) {
    throw std::runtime_error(where + ": the saved MBPO model has obs_dim " + std::to_string(obs_dim) + ", act_dim " +
                             std::to_string(act_dim) + ", " + std::to_string(members) + " members; this one " +
                             std::to_string(obs_dim_) + ", " + std::to_string(act_dim_) + ", " +
                             std::to_string(settings_.members));
  }
  if (capacity != static_cast<uint64_t>(capacity_)) {
    throw std::runtime_error(where + ": the saved MBPO model holds " + std::to_string(capacity) +
                             " real transitions, this one " + std::to_string(capacity_) + " (real_buffer_size)");
  }
  if (size > capacity || next >= capacity || (size < capacity && next != size)) {
    throw std::runtime_error(where + ": the saved MBPO model's buffer (" + std::to_string(size) + " rows, next " +
                             std::to_string(next) + ") is inconsistent");
  }
  // the rows are preallocated (capacity_); ReadFloats checks that the bytes are there
  in.ReadFloats(inputs_.data(), static_cast<size_t>(size * inputs_.cols()));
  in.ReadFloats(targets_.data(), static_cast<size_t>(size * targets_.cols()));
  const uint64_t params = in.ReadU64();
  if (params != static_cast<uint64_t>(ensemble_.parameters().size())) {
    throw std::runtime_error(where + ": the saved MBPO ensemble has " + std::to_string(params) +
                             " parameters, this one " + std::to_string(ensemble_.parameters().size()) +
                             " (other hidden sizes?)");
  }
  in.ReadFloats(ensemble_.parameters().data(), params);
  in.ReadFloats(norm_mean_.data(), norm_mean_.size());
  in.ReadFloats(norm_std_.data(), norm_std_.size());
  adam_.Deserialize(in);
  rng_ = LoadRng(in.ReadString(), where);
  fits_ = in.ReadCounter("the MBPO model's fit count");
  for (int& e : elites_) {
    e = in.ReadI32();
    if (e < 0 || e >= settings_.members) {
      throw std::runtime_error(where + ": elite index " + std::to_string(e) + " outside the ensemble");
    }
  }
  in.ReadDoubles(best_mse_.data(), best_mse_.size());
  last_fit_.epochs = in.ReadI32();
  last_fit_.train_loss = in.ReadF64();
  last_fit_.holdout_mse = in.ReadF64();
  last_fit_.train_rows = in.ReadI32();
  last_fit_.holdout_rows = in.ReadI32();
  size_ = static_cast<long>(size);
  next_ = static_cast<long>(next);
  if (fits_ > 0) ensemble_.SetInputNormalisation(norm_mean_, norm_std_);
}

void MbpoModel::SampleStartStates(int rows, copac::Rng& rng, Eigen::Ref<nn::Matrix> obs) const {
  if (size_ == 0) throw std::logic_error("MbpoModel::SampleStartStates with no stored transitions");
  for (int i = 0; i < rows; ++i) {
    const long k = static_cast<long>(copac::UniformIndex(rng, static_cast<uint64_t>(size_)));
    obs.row(i) = inputs_.row(k).head(obs_dim_);
  }
}

void MbpoModel::UpdateNormalisation() {
  // in double: thousands of rows of float sums lose digits the deviation needs
  const int in = obs_dim_ + act_dim_;
  for (int j = 0; j < in; ++j) {
    double sum = 0.0, sq = 0.0;
    for (long i = 0; i < size_; ++i) sum += inputs_(i, j);
    const double mean = sum / static_cast<double>(size_);
    for (long i = 0; i < size_; ++i) sq += (inputs_(i, j) - mean) * (inputs_(i, j) - mean);
    norm_mean_[j] = static_cast<float>(mean);
    norm_std_[j] = static_cast<float>(std::sqrt(sq / static_cast<double>(size_)));
  }
  ensemble_.SetInputNormalisation(norm_mean_, norm_std_);
}

void MbpoModel::HoldoutMse(int n_val, std::vector<double>& mse) {
  // every member on every hold-out row, batch_size rows per member at a time
  const int m = settings_.members, b = settings_.batch_size;
  std::fill(mse.begin(), mse.end(), 0.0);
  for (int start = 0; start < n_val; start += b) {
    const int rows = std::min(b, n_val - start);
    for (int e = 0; e < m; ++e) {
      offsets_[e] = e * rows;
      for (int i = 0; i < rows; ++i) {
        const long k = perm_[start + i];
        batch_x_.row(e * rows + i) = inputs_.row(k);
        batch_y_.row(e * rows + i) = targets_.row(k);
      }
    }
    offsets_[m] = m * rows;
    ensemble_.Forward(batch_x_, offsets_, ws_);
    for (int e = 0; e < m; ++e) mse[e] += ensemble_.GroupMse(batch_y_, ws_, e) * rows;
  }
  for (int e = 0; e < m; ++e) mse[e] /= n_val;
}

ModelFitStats MbpoModel::Fit() {
  if (size_ < 5) {
    throw std::logic_error("MbpoModel::Fit needs at least 5 stored transitions, has " + std::to_string(size_));
  }
  const int m = settings_.members, b = settings_.batch_size;
  const long n = size_;
  const int n_val = std::max(1, static_cast<int>(static_cast<double>(n) * settings_.holdout_ratio));
  const long n_train = n - n_val;
  // a fresh split: Fisher-Yates over [0, n)
  for (long i = 0; i < n; ++i) perm_[i] = i;
  for (long i = n - 1; i > 0; --i) {
    const long j = static_cast<long>(copac::UniformIndex(rng_, static_cast<uint64_t>(i + 1)));
    std::swap(perm_[i], perm_[j]);
  }
  UpdateNormalisation();

  HoldoutMse(n_val, best_mse_);
  bool have_snapshot = false;
  int epochs_since_improvement = 0, epoch = 0;
  double train_loss = 0.0;
  while (epoch < settings_.max_epochs && epochs_since_improvement < settings_.patience) {
    for (int e = 0; e < m; ++e) {
      for (long i = 0; i < n_train; ++i) {
        boot_[e][i] = perm_[n_val + static_cast<long>(copac::UniformIndex(rng_, static_cast<uint64_t>(n_train)))];
      }
    }
    double loss_sum = 0.0;
    int batches = 0;
    for (long start = 0; start < n_train; start += b) {
      const int rows = static_cast<int>(std::min<long>(b, n_train - start));
      for (int e = 0; e < m; ++e) {
        offsets_[e] = e * rows;
        for (int i = 0; i < rows; ++i) {
          const long k = boot_[e][start + i];
          batch_x_.row(e * rows + i) = inputs_.row(k);
          batch_y_.row(e * rows + i) = targets_.row(k);
        }
      }
      offsets_[m] = m * rows;
      ensemble_.Forward(batch_x_, offsets_, ws_);
      const double loss = ensemble_.NllLoss(batch_y_, ws_, /*backward=*/true);
      if (!std::isfinite(loss)) {
        throw std::runtime_error("MbpoModel::Fit: non-finite loss in fit " + std::to_string(fits_) + ", epoch " +
                                 std::to_string(epoch) + "; the ensemble was not changed by it");
      }
      adam_.Step(ensemble_.parameters(), ensemble_.gradients());
      loss_sum += loss;
      ++batches;
    }
    train_loss = loss_sum / batches;
    ++epoch;
    HoldoutMse(n_val, mse_);
    bool improved = false;
    for (int e = 0; e < m; ++e) {
      const double gain = (best_mse_[e] - mse_[e]) / std::fabs(best_mse_[e]);
      if (gain > settings_.improvement_threshold) {
        best_mse_[e] = mse_[e];
        improved = true;
      }
    }
    if (improved) {
      snapshot_ = ensemble_.parameters();
      have_snapshot = true;
      epochs_since_improvement = 0;
    } else {
      ++epochs_since_improvement;
    }
  }
  if (have_snapshot) ensemble_.parameters() = snapshot_;

  // elites: the lowest best hold-out errors; an insertion sort, stable on ties (deterministic)
  // and allocation-free, unlike std::stable_sort
  int order[64];
  for (int e = 0; e < m; ++e) {
    int k = e;
    for (; k > 0 && best_mse_[order[k - 1]] > best_mse_[e]; --k) order[k] = order[k - 1];
    order[k] = e;
  }
  double elite_mse = 0.0;
  for (int k = 0; k < settings_.elites; ++k) {
    elites_[k] = order[k];
    elite_mse += best_mse_[order[k]];
  }
  ++fits_;
  last_fit_.epochs = epoch;
  last_fit_.train_loss = train_loss;
  last_fit_.holdout_mse = elite_mse / settings_.elites;
  last_fit_.train_rows = static_cast<int>(n_train);
  last_fit_.holdout_rows = n_val;
  return last_fit_;
}

}  // namespace copac
