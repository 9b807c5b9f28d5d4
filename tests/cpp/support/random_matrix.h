// Test inputs: a matrix of independent N(0, scale^2) draws, filled in storage order.
#pragma once

#include <random>

#include "nn/types.h"

namespace copac::nn {

inline Matrix RandomMatrix(int rows, int cols, std::mt19937_64& rng, float scale = 1.0f) {
  std::normal_distribution<float> dist(0.0f, scale);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = dist(rng);
  return m;
}

}  // namespace copac::nn
