#include "brain/electrodes.h"

#include <cmath>
#include <stdexcept>

namespace copac::brain {

void ElectrodeSettings::Validate() const {
  if (count < 1) throw std::invalid_argument("ElectrodeSettings.count should be >= 1, got " + std::to_string(count));
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("ElectrodeSettings.sigma should be positive, got " + std::to_string(sigma));
  }
  if (!(decay > 0 && decay <= 1)) {
    throw std::invalid_argument("ElectrodeSettings.decay should be in (0, 1], got " + std::to_string(decay));
  }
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

Electrodes::Electrodes(int n_units, ElectrodeSettings settings) : settings_(settings) {
  settings_.Validate();
  const int k_count = settings_.count;
  if (n_units < k_count) {
    throw std::invalid_argument("cannot place " + std::to_string(k_count) + " electrodes on " +
                                std::to_string(n_units) + " units");
  }
  weights_.resize(n_units, k_count);
  for (int k = 0; k < k_count; ++k) {
    // centres c_k = k * n / (K + 1), k = 1..K; weights phi((i - c_k) / sigma), normalised
    const double centre = (k + 1) * static_cast<double>(n_units) / (k_count + 1);
    double total = 0.0;
    for (int i = 0; i < n_units; ++i) {
      const double z = (i - centre) / settings_.sigma;
      const double w = std::exp(-0.5 * z * z);
      weights_(i, k) = static_cast<float>(w);
      total += w;
    }
    if (!(total > 0)) {
      // so narrow that every weight underflowed: the electrode drives its nearest unit
      weights_.col(k).setZero();
      weights_(static_cast<int>(std::lround(centre)), k) = 1.0f;
    } else {
      weights_.col(k) /= static_cast<float>(total);
    }
  }
  buffer_ = Eigen::VectorXf::Zero(n_units);
  stim_ = Eigen::VectorXf::Zero(k_count);
}

void Electrodes::Reset() { buffer_.setZero(); }

void Electrodes::Step(const double* stim, Eigen::Ref<Eigen::VectorXf> current) {
  for (int k = 0; k < settings_.count; ++k) stim_[k] = static_cast<float>(stim[k]);
  buffer_.noalias() += weights_ * stim_;
  current = buffer_;
  buffer_ *= static_cast<float>(1.0 - settings_.decay);
}

}  // namespace copac::brain
