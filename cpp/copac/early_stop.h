// The early-stopping rule SPEC 5 and 7 share: stop fitting when the mean epoch loss improved
// by less than `min_improvement` over the last `patience` epochs.
#pragma once

#include <vector>

namespace copac {

class EarlyStop {
 public:
  EarlyStop(int patience, double min_improvement) : patience_(patience), min_improvement_(min_improvement) {}

  // Records one epoch's mean loss; true when fitting should stop.
  bool Stop(double epoch_loss) {
    losses_.push_back(epoch_loss);
    const size_t n = losses_.size();
    return static_cast<int>(n) > patience_ && losses_[n - 1 - patience_] - losses_.back() < min_improvement_;
  }

 private:
  int patience_;
  double min_improvement_;
  std::vector<double> losses_;
};

}  // namespace copac
