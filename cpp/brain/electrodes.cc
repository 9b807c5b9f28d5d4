#include "brain/electrodes.h"
#include "base/field_check.h"

#include <cmath>
#include <stdexcept>

namespace copac::brain {
namespace {

void CheckKernel(double gain, double decay) {
  const FieldCheck check("ElectrodeLayout");
  check.Require(std::isfinite(gain) && gain > 0, "gain", "positive and finite", gain);
  check.Require(decay > 0 && decay <= 1, "decay", "in (0, 1]", decay);
}

void CheckShape(int n_units, int count) {
  const FieldCheck check("ElectrodeLayout");
  check.Require(n_units >= 1, "units", ">= 1", n_units);
  check.Require(count >= 1, "count", ">= 1 electrode", count);
}

}  // namespace

void ElectrodeSettings::Validate() const {
  const FieldCheck check("ElectrodeSettings");
  check.Require(count >= 1, "count", ">= 1", count);
  check.Require(std::isfinite(sigma) && sigma > 0, "sigma", "positive and finite", sigma);
  check.Require(decay > 0 && decay <= 1, "decay", "in (0, 1]", decay);
}

ElectrodeSettings ElectrodePreset(const std::string& name, int stim_dim) {
  if (name == "icml") return ElectrodeSettings{stim_dim, 0.1, 1.0};
  if (name == "bryan") {
    if (stim_dim != 16) {
      throw std::invalid_argument("the 'bryan' electrode preset has 16 electrodes; stim_dim is " +
                                  std::to_string(stim_dim));
    }
    return ElectrodeSettings{16, 2.175, 0.3};
  }
  throw std::invalid_argument("unknown electrode preset '" + name + "' (expected icml or bryan)");
}

void ElectrodeLayout::Validate() const {
  CheckShape(units(), count());
  CheckKernel(gain, decay);
  const FieldCheck check("ElectrodeLayout");
  for (int k = 0; k < count(); ++k) {
    for (int i = 0; i < units(); ++i) {
      const float w = weights(i, k);
      check.Require(std::isfinite(w) && w >= 0,
                    "weights[unit " + std::to_string(i) + ", electrode " + std::to_string(k) + "]", "finite and >= 0",
                    w);
    }
    const double total = weights.col(k).cast<double>().sum();
    check.Require(std::abs(total - 1.0) <= 1e-4, "weights of electrode " + std::to_string(k), "summing to 1", total);
  }
}

ElectrodeLayout GaussianLayout(int n_units, const std::vector<double>& centres, double sigma, double gain,
                               double decay) {
  const int k_count = static_cast<int>(centres.size());
  CheckShape(n_units, k_count);
  CheckKernel(gain, decay);
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("the electrodes' width sigma should be positive and finite, got " +
                                std::to_string(sigma));
  }
  ElectrodeLayout layout;
  layout.gain = gain;
  layout.decay = decay;
  layout.weights.resize(n_units, k_count);
  for (int k = 0; k < k_count; ++k) {
    const double centre = centres[k];
    if (!(centre >= 0 && centre <= n_units - 1)) {
      throw std::invalid_argument("electrode " + std::to_string(k) + "'s centre should be in [0, " +
                                  std::to_string(n_units - 1) + "], got " + std::to_string(centre));
    }
    double total = 0.0;
    for (int i = 0; i < n_units; ++i) {
      const double z = (i - centre) / sigma;
      const double w = std::exp(-0.5 * z * z);
      layout.weights(i, k) = static_cast<float>(w);
      total += w;
    }
    if (!(total > 0)) {
      // so narrow that every weight underflowed: the electrode drives its nearest unit
      layout.weights.col(k).setZero();
      layout.weights(static_cast<int>(std::lround(centre)), k) = 1.0f;
    } else {
      layout.weights.col(k) /= static_cast<float>(total);
    }
  }
  return layout;
}

ElectrodeLayout EvenLayout(int n_units, const ElectrodeSettings& settings) {
  settings.Validate();
  const int k_count = settings.count;
  if (n_units < k_count) {
    throw std::invalid_argument("cannot place " + std::to_string(k_count) + " electrodes on " +
                                std::to_string(n_units) + " units");
  }
  std::vector<double> centres(k_count);
  for (int k = 0; k < k_count; ++k) centres[k] = (k + 1) * static_cast<double>(n_units) / (k_count + 1);
  return GaussianLayout(n_units, centres, settings.sigma, 1.0, settings.decay);
}

ElectrodeLayout UnitListLayout(int n_units, const std::vector<std::vector<int>>& units, double gain, double decay) {
  const int k_count = static_cast<int>(units.size());
  CheckShape(n_units, k_count);
  CheckKernel(gain, decay);
  ElectrodeLayout layout;
  layout.gain = gain;
  layout.decay = decay;
  layout.weights = nn::Matrix::Zero(n_units, k_count);
  for (int k = 0; k < k_count; ++k) {
    if (units[k].empty()) throw std::invalid_argument("electrode " + std::to_string(k) + " has no units");
    for (int i : units[k]) {
      if (i < 0 || i >= n_units) {
        throw std::invalid_argument("electrode " + std::to_string(k) + "'s unit should be in [0, " +
                                    std::to_string(n_units) + "), got " + std::to_string(i));
      }
      if (layout.weights(i, k) != 0.0f) {
        throw std::invalid_argument("electrode " + std::to_string(k) + " lists unit " + std::to_string(i) + " twice");
      }
      layout.weights(i, k) = 1.0f / static_cast<float>(units[k].size());
    }
  }
  return layout;
}

ElectrodeLayout WeightLayout(nn::Matrix weights, double gain, double decay) {
  CheckShape(static_cast<int>(weights.rows()), static_cast<int>(weights.cols()));
  ElectrodeLayout layout;
  layout.gain = gain;
  layout.decay = decay;
  for (int k = 0; k < weights.cols(); ++k) {
    double total = 0.0;
    for (int i = 0; i < weights.rows(); ++i) {
      const float w = weights(i, k);
      if (!std::isfinite(w) || w < 0) {
        throw std::invalid_argument("electrode weights[unit " + std::to_string(i) + ", electrode " + std::to_string(k) +
                                    "] should be finite and >= 0, got " + std::to_string(w));
      }
      total += w;
    }
    if (!(total > 0)) throw std::invalid_argument("electrode " + std::to_string(k) + " has no weight on any unit");
    weights.col(k) /= static_cast<float>(total);
  }
  layout.weights = std::move(weights);
  layout.Validate();
  return layout;
}

Electrodes::Electrodes(int n_units, ElectrodeSettings settings) : Electrodes(EvenLayout(n_units, settings)) {}

Electrodes::Electrodes(ElectrodeLayout layout) : layout_(std::move(layout)) {
  layout_.Validate();
  buffer_ = Eigen::VectorXf::Zero(layout_.units());
  stim_ = Eigen::VectorXf::Zero(layout_.count());
}

void Electrodes::Reset() { buffer_.setZero(); }

void Electrodes::Step(const double* stim, Eigen::Ref<Eigen::VectorXf> current) { StepOn(stim, buffer_, current); }

void Electrodes::StepOn(const double* stim, Eigen::Ref<Eigen::VectorXf> buffer, Eigen::Ref<Eigen::VectorXf> current) {
  for (int k = 0; k < layout_.count(); ++k) stim_[k] = static_cast<float>(layout_.gain * stim[k]);
  buffer.noalias() += layout_.weights * stim_;
  current = buffer;
  buffer *= static_cast<float>(1.0 - layout_.decay);
}

}  // namespace copac::brain
