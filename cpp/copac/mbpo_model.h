// MBPO's dynamics model (Janner et al. 2019, on mbrl-lib's defaults): a Gaussian MLP ensemble
// predicting [next_obs - obs, reward] from [obs, action], fitted on the real transitions it
// holds. A fit (mbrl-lib's ModelTrainer.train):
//   - a fresh random split of everything stored: holdout_ratio for hold-out, the rest to train;
//   - the input normalisation (mean and deviation per input) from all stored transitions;
//   - epochs over the training rows, each member on its own bootstrap resample (drawn anew each
//     epoch), minibatches of batch_size per member, Adam (L2 weight decay) on the summed loss;
//   - after each epoch the hold-out MSE of each member's mean; an epoch counts as an improvement
//     if any member's error fell by more than improvement_threshold (relative) below its best,
//     and then the whole ensemble is snapshotted; the fit stops after `patience` epochs without
//     one (or at max_epochs, a cap the original does not have) and restores the last snapshot;
//   - the elites: the `elites` members with the lowest best hold-out error.
// Training continues from the previous fit's weights and optimiser state, as in mbrl-lib.
#pragma once

#include <cstdint>
#include <vector>

#include "nn/adam.h"
#include "nn/binary_io.h"
#include "nn/gaussian_ensemble.h"
#include "base/random.h"

namespace copac {

struct MbpoModelSettings {
  int members = 7;
  int elites = 5;
  std::vector<int> hidden = {200, 200, 200, 200};  // SiLU
  float lr = 1e-3f;
  float weight_decay = 1e-5f;
  int batch_size = 256;
  double holdout_ratio = 0.2;
  int patience = 5;  // epochs without improvement before a fit stops
  double improvement_threshold = 0.01;
  int max_epochs = 200;  // a safety cap on one fit
  void Validate() const;
};

struct ModelFitStats {
  int epochs = 0;            // epochs trained in the last fit
  double train_loss = 0.0;   // mean loss of the last epoch's minibatches
  double holdout_mse = 0.0;  // mean over the elites of their best hold-out MSE
  int train_rows = 0, holdout_rows = 0;
};

class MbpoModel {
 public:
  // Holds up to `capacity` real transitions (the oldest replaced beyond that). Allocates
  // everything a fit needs here. Throws std::invalid_argument on bad dimensions or settings.
  MbpoModel(int obs_dim, int act_dim, long capacity, MbpoModelSettings settings, uint64_t seed);

  // One real transition; `action` in the learner's [-1, 1] units. Throws std::invalid_argument
  // on a non-finite value (nothing is stored).
  void Add(const double* obs, const double* action, double reward, const double* next_obs);
  // A fit as described above; needs at least 5 stored transitions (so that the hold-out has
  // one). Allocates nothing.
  ModelFitStats Fit();

  // Writes `rows` observations drawn uniformly from the stored transitions' start states into
  // the first rows of obs (rows x obs_dim at least).
  void SampleStartStates(int rows, copac::Rng& rng, Eigen::Ref<nn::Matrix> obs) const;

  // Everything later fits depend on (checkpoints): the stored transitions, the ensemble's
  // parameters and input normalisation, Adam's moments, the RNG, the fit count, the elites and
  // their errors. Deserialize checks dimensions, capacity and architecture first and throws
  // std::runtime_error naming what differs.
  void Serialize(nn::BinaryWriter& out) const;
  void Deserialize(nn::BinaryReader& in);

  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  long size() const { return size_; }
  long capacity() const { return capacity_; }
  bool fitted() const { return fits_ > 0; }
  long fits() const { return fits_; }
  const std::vector<int>& elites() const { return elites_; }
  const std::vector<double>& holdout_mse() const { return best_mse_; }  // per member, last fit
  const ModelFitStats& last_fit() const { return last_fit_; }
  const MbpoModelSettings& settings() const { return settings_; }
  nn::GaussianEnsemble& ensemble() { return ensemble_; }
  const nn::GaussianEnsemble& ensemble() const { return ensemble_; }

 private:
  // Hold-out MSE of every member's mean over the first n_val rows of perm_.
  void HoldoutMse(int n_val, std::vector<double>& mse);
  void UpdateNormalisation();

  MbpoModelSettings settings_;
  int obs_dim_, act_dim_;
  long capacity_;
  long size_ = 0, next_ = 0;
  nn::Matrix inputs_;   // capacity x (obs + act)
  nn::Matrix targets_;  // capacity x (obs + 1): [next_obs - obs, reward]
  nn::GaussianEnsemble ensemble_;
  nn::Adam adam_;
  copac::Rng rng_;
  long fits_ = 0;
  std::vector<int> elites_;
  std::vector<double> best_mse_, mse_;
  ModelFitStats last_fit_;

  // fit scratch, allocated in the constructor
  std::vector<long> perm_;               // hold-out rows first, then training rows
  std::vector<std::vector<long>> boot_;  // per member: a bootstrap resample of training rows
  std::vector<int> offsets_;
  nn::Matrix batch_x_, batch_y_;  // members * batch_size rows
  nn::EnsembleWorkspace ws_;
  nn::Vector snapshot_;
  nn::RowVector norm_mean_, norm_std_;
};

}  // namespace copac
