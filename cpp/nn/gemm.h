// The products that dominate training, on row-major float matrices, through OpenBLAS when the
// build has it (COPAC_USE_OPENBLAS) and through Eigen otherwise. OpenBLAS 0.3.21's small-matrix
// kernels (the AVX-512 ones this machine uses) are allocation-free for the a * b^T and a^T * b
// forms at every shape we tried, but its plain a * b kernel calls malloc when c has a column
// count that is not a multiple of 16; Gemm sends those shapes to Eigen.
#pragma once

#include "nn/types.h"

namespace copac::nn {

// c = a * b^T, with a: m x k, b: n x k, c: m x n (already sized).
void GemmTransB(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c);

// c = a^T * b, with a: k x m, b: k x n, c: m x n (already sized).
void GemmTransA(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c);

// c = a * b, with a: m x k, b: k x n, c: m x n (already sized).
void Gemm(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c);

}  // namespace copac::nn
