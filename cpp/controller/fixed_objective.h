// CopAC's objective J(c) = min(Q1, Q2)(s, f_hat(s, c)) and dJ/dc for a fixed batch of candidate
// stimulations, on FixedMlp networks: copac::StimObjective's computation with every buffer sized
// at construction, for copac::ScreenedAscent (copac/screened_ascent.h). No allocation, no throw.
#pragma once

#include <cstddef>

#include "controller/fixed_mlp.h"

namespace copac::controller {

class FixedObjective {
 public:
  FixedObjective() = default;
  // Binds the networks (which must outlive this, fit each other and keep their parameters) and
  // sizes for `rows` candidates; without `gradient`, Evaluate must be called with gradient = false.
  // Without `gradient` the candidates go through the three networks kTileRows at a time (values
  // need no activations kept across the batch): the buffers a decision writes stay a few tens of
  // kilobytes however large the batch, which matters when a loop's caches go cold between
  // periods. With it, all rows at once.
  static constexpr int kTileRows = 32;
  void Resize(const FixedMlp* f_hat, const FixedMlp* q1, const FixedMlp* q2, int obs_dim, int stim_dim, int rows,
              bool gradient);

  void SetState(const double* obs) noexcept;
  // value()(i) = J(c.row(i)); with `gradient`, gradient().row(i) = dJ/dc there.
  void Evaluate(const nn::Matrix& c, bool gradient) noexcept;
  const nn::Vector& value() const { return value_; }
  const nn::Matrix& gradient() const { return grad_c_; }

  size_t bytes() const;

 private:
  const FixedMlp *f_hat_ = nullptr, *q_[2] = {nullptr, nullptr};
  int obs_dim_ = 0, stim_dim_ = 0, act_dim_ = 0, rows_ = 0, tile_ = 0;
  FixedMlpPass model_pass_, critic_pass_[2];  // the observation folded into each one's layer 0
  nn::Vector obs_;
  nn::Matrix grad_q_[2], grad_a_, grad_c_;
  nn::Vector value_;
};

}  // namespace copac::controller
