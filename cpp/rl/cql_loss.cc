#include "rl/cql_loss.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac::rl {

CqlLossTerms CqlCriticLoss(const Eigen::Ref<const Matrix>& q, const Eigen::Ref<const Vector>& log_density,
                           const Eigen::Ref<const Vector>& target, float weight, float temperature, Matrix& grad_q) {
  const long b = target.size();
  if (b <= 0 || q.cols() != 1 || q.rows() % b != 0 || q.rows() / b < 2 || log_density.size() != q.rows() - b) {
    throw std::invalid_argument("CqlCriticLoss expects q of (1 + K) * B rows with K >= 1 (B = " + std::to_string(b) +
                                ", got " + std::to_string(q.rows()) + ") and K * B log densities (got " +
                                std::to_string(log_density.size()) + ")");
  }
  if (!(temperature > 0)) throw std::invalid_argument("CqlCriticLoss: temperature should be positive");
  const long k_count = q.rows() / b - 1;
  const double inv_b = 1.0 / static_cast<double>(b);
  grad_q.resize(q.rows(), 1);
  CqlLossTerms terms;
  for (long i = 0; i < b; ++i) {
    // the dataset pair: TD error and the "push up" term
    const double err = static_cast<double>(q(i, 0)) - target[i];
    terms.td += err * err * inv_b;
    terms.data_q += q(i, 0) * inv_b;
    grad_q(i, 0) = static_cast<float>((2.0 * err - weight) * inv_b);
    // the sampled pairs: a stable log-sum-exp, whose gradient is the softmax over k
    double top = -INFINITY;
    for (long k = 0; k < k_count; ++k) {
      const long row = b + k * b + i;
      top = std::fmax(top, (q(row, 0) - static_cast<double>(log_density[row - b])) / temperature);
    }
    double sum = 0.0;
    for (long k = 0; k < k_count; ++k) {
      const long row = b + k * b + i;
      const double e = std::exp((q(row, 0) - static_cast<double>(log_density[row - b])) / temperature - top);
      grad_q(row, 0) = static_cast<float>(e);  // normalised below
      sum += e;
    }
    terms.logsumexp += temperature * (top + std::log(sum)) * inv_b;
    // d/dQ_ik of w * T * mean_i lse_i = w * softmax_ik / B (the temperature cancels)
    const double scale = weight * inv_b / sum;
    for (long k = 0; k < k_count; ++k) {
      const long row = b + k * b + i;
      grad_q(row, 0) = static_cast<float>(grad_q(row, 0) * scale);
    }
  }
  terms.total = terms.td + weight * (terms.logsumexp - terms.data_q);
  return terms;
}

}  // namespace copac::rl
