// Matrix and vector types shared by the neural-network code.
#pragma once

#include <Eigen/Core>

namespace copac::nn {

// A batch is row-major: one sample per row, B x features.
using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXf;
using RowVector = Eigen::RowVectorXf;

}  // namespace copac::nn
