#include "copac/grid_search.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac {
namespace {
// chunks of at most this many candidates keep every layer's activations in L2
constexpr long kChunk = 1024;
}  // namespace

GridSearch::GridSearch(int obs_dim, int stim_dim, int points_per_dim, double amplitude) {
  if (obs_dim < 1 || stim_dim < 1 || points_per_dim < 2 || !(amplitude > 0)) {
    throw std::invalid_argument("GridSearch needs obs_dim, stim_dim >= 1, points_per_dim >= 2, amplitude > 0");
  }
  const double count = std::pow(static_cast<double>(points_per_dim), stim_dim);
  if (count > 4e6) {
    throw std::invalid_argument("a grid of " + std::to_string(points_per_dim) + "^" + std::to_string(stim_dim) +
                                " candidates is too large; use the gradient or CEM search for this stim_dim");
  }
  size_ = static_cast<long>(count);
  const long chunks = (size_ + kChunk - 1) / kChunk;
  const long rows = (size_ + chunks - 1) / chunks;
  grid_.resize(chunks * rows, stim_dim);
  // candidate i enumerates the grid like nested loops, last dimension fastest
  for (long i = 0; i < size_; ++i) {
    long rest = i;
    for (int k = stim_dim - 1; k >= 0; --k) {
      const long index = rest % points_per_dim;
      rest /= points_per_dim;
      grid_(i, k) = static_cast<float>(-amplitude + 2.0 * amplitude * index / (points_per_dim - 1));
    }
  }
  // padding repeats the last candidate; ties go to the first, so it is never chosen over it
  for (long i = size_; i < grid_.rows(); ++i) grid_.row(i) = grid_.row(size_ - 1);
  objective_ = std::make_unique<StimObjective>(obs_dim, stim_dim, static_cast<int>(rows));
}

double GridSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) {
  objective_->CheckNetworks(f_hat, q1, q2);
  objective_->SetState(obs, f_hat);
  const long rows = objective_->rows();
  long best = 0;
  float best_value = -INFINITY;
  for (long start = 0; start < grid_.rows(); start += rows) {
    objective_->Evaluate(grid_.middleRows(start, rows), f_hat, q1, q2, /*gradient=*/false);
    for (long i = 0; i < rows; ++i) {
      if (objective_->value()[i] > best_value) {
        best_value = objective_->value()[i];
        best = start + i;
      }
    }
  }
  for (int k = 0; k < stim_dim(); ++k) stim[k] = grid_(best, k);
  return best_value;
}

}  // namespace copac
