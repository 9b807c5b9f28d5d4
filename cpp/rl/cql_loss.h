// The critic loss of CQL(H) (Kumar et al. 2020, "Conservative Q-Learning for Offline RL",
// eq. 4 with the importance-sampled log-sum-exp of their appendix F) for one critic of a batch:
//
//   L = mean_i (Q(s_i, a_i) - y_i)^2
//     + w * ( T * mean_i log sum_k exp((Q(s_i, a_ik) - log mu_k(a_ik | s_i)) / T)
//             - mean_i Q(s_i, a_i) )
//
// (a_i the dataset action, y_i the TD target, a_ik the K sampled actions of state i with the
// log density log mu_k of the distribution each was drawn from: uniform on [-1, 1]^A, or the
// current policy at s_i or at s'_i). Dividing exp(Q) by the sampling density turns the sum into
// an importance-sampled estimate of log integral exp(Q(s, a)) da, the soft maximum that CQL(H)
// pushes down while it pushes up Q on the data. The constant log K is left out: it changes the
// loss value, not its gradient. The squared error is the reference implementation's MSE (no 1/2).
#pragma once

#include "nn/types.h"

namespace copac::rl {

using nn::Matrix;
using nn::Vector;

struct CqlLossTerms {
  double td = 0;         // mean squared TD error
  double logsumexp = 0;  // T * mean_i logsumexp_k((Q_ik - log mu_ik) / T)
  double data_q = 0;     // mean_i Q(s_i, a_i)
  double total = 0;      // td + weight * (logsumexp - data_q)
};

// q: (B + K * B) x 1, the critic on the dataset pairs (rows 0..B-1) followed by K blocks of B
// sampled pairs (row B + k * B + i is state i's k-th sampled action). log_density: K * B entries in
// the same block order. target: B TD targets (held fixed). Writes dL/dq into grad_q (same shape
// as q, sized here; no allocation once sized) and returns the loss's terms.
CqlLossTerms CqlCriticLoss(const Eigen::Ref<const Matrix>& q, const Eigen::Ref<const Vector>& log_density,
                           const Eigen::Ref<const Vector>& target, float weight, float temperature, Matrix& grad_q);

}  // namespace copac::rl
