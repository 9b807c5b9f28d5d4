// Stimulation argmax by projected gradient ascent from several starts (SPEC 6's alternative to
// the grid for stim_dim > 3): maximises min(Q1, Q2)(s, f_hat(s, c)) over c in the box,
// all starts advanced together as one batch, differentiating through the critics and f_hat.
#pragma once

#include <array>

#include "nn/mlp.h"

namespace copac {

struct GradientSearchSettings {
  int starts = 16;          // c = 0 plus starts - 1 fixed points spread over the box
  int iterations = 40;      // ascent steps per start
  double step = 0.1;        // first step length, as a fraction of the box's half-width
  uint64_t seed = 0;        // places the fixed starting points
  void Validate() const;
};

class GradientSearch {
 public:
  GradientSearch(int obs_dim, int stim_dim, double amplitude, GradientSearchSettings settings);

  // Writes the best stimulation seen (stim_dim) and returns its objective. Deterministic for
  // a given input; allocation-free after the first call with the same networks.
  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim);

  int obs_dim() const { return obs_dim_; }
  int stim_dim() const { return stim_dim_; }

 private:
  // objective per start at the current c_; fills grad_c_ with its gradient when asked
  void Evaluate(const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, bool gradient);

  int obs_dim_, stim_dim_;
  double amplitude_;
  GradientSearchSettings settings_;
  nn::Matrix starts_, c_, grad_c_, model_in_, critic_in_, grad_q_[2], grad_a_;
  nn::Vector value_;
  nn::MlpWorkspace model_ws_;
  std::array<nn::MlpWorkspace, 2> critic_ws_;
};

}  // namespace copac
