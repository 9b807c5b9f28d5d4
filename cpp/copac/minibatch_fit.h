// The fitting loop f_hat (docs/spec.md §5) and Q calibration (docs/spec.md §7) share: shuffled minibatch epochs
// until the early stop, which comes when the mean epoch loss improved by less than
// `min_improvement` over the last `patience` epochs.
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

#include "base/random.h"
#include "nn/types.h"

namespace copac {

struct FitReport {
  int epochs = 0;
  double loss = 0.0;      // mean minibatch loss of the last epoch
  bool converged = true;  // false when an iterative solver (the lm fitter) ended without converging
};

struct FitSchedule {
  int batch_size;
  int max_epochs;
  int patience;
  double min_improvement;
};

// step(rows, count) trains on the `count` examples rows[0..count) and returns their loss.
template <class Step>
FitReport FitMinibatches(long examples, const FitSchedule& schedule, copac::Rng& rng, Step&& step) {
  std::vector<long> order(examples);
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> losses;
  FitReport report;
  for (int epoch = 0; epoch < schedule.max_epochs; ++epoch) {
    for (long i = examples - 1; i > 0; --i) std::swap(order[i], order[copac::UniformIndex(rng, i + 1)]);
    double total = 0.0;
    long batches = 0;
    for (long start = 0; start < examples; start += schedule.batch_size, ++batches) {
      total += step(&order[start], std::min<long>(schedule.batch_size, examples - start));
    }
    report.epochs = epoch + 1;
    report.loss = total / batches;
    losses.push_back(report.loss);
    const size_t n = losses.size(), p = static_cast<size_t>(schedule.patience);
    if (n > p && losses[n - 1 - p] - losses.back() < schedule.min_improvement) break;
  }
  return report;
}

// out (count x width) = the rows rows[0..count) of a row-major store of `width` floats per example:
// a step's minibatch.
inline void GatherRows(const std::vector<float>& store, int width, const long* rows, long count, nn::Matrix& out) {
  out.resize(count, width);
  for (long r = 0; r < count; ++r) std::copy_n(&store[rows[r] * width], width, &out(r, 0));
}

}  // namespace copac
