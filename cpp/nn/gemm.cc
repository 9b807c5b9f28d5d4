#include "nn/gemm.h"

#ifdef COPAC_USE_OPENBLAS
extern "C" {
void sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const float* alpha,
            const float* a, const int* lda, const float* b, const int* ldb, const float* beta, float* c,
            const int* ldc);
void openblas_set_num_threads(int num_threads);
}
#endif

namespace copac::nn {

#ifdef COPAC_USE_OPENBLAS
namespace {
// One core per learner: OpenBLAS would otherwise start a thread per core for every product,
// which costs more than it gains at these sizes and competes with the caller's own threads.
const bool kSingleThreaded = (openblas_set_num_threads(1), true);

// c (row-major m x n) = op(a) op(b) with k the inner size, as the column-major product
// c^T = op(b)^T op(a)^T: trans_b and trans_a are sgemm's flags for b and a, in that order.
void RowMajorSgemm(const char* trans_b, const char* trans_a, int m, int n, int k, const Eigen::Ref<const Matrix>& a,
                   const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c) {
  (void)kSingleThreaded;
  const int lda = static_cast<int>(a.outerStride()), ldb = static_cast<int>(b.outerStride());
  const int ldc = static_cast<int>(c.outerStride());
  const float one = 1.0f, zero = 0.0f;
  sgemm_(trans_b, trans_a, &n, &m, &k, &one, b.data(), &ldb, a.data(), &lda, &zero, c.data(), &ldc);
}
}  // namespace
#endif

// BLAS is column-major: a row-major m x n matrix is its column-major n x m transpose, so
// c = a b^T becomes c^T = b a^T, c = a^T b becomes c^T = b^T a, and c = a b becomes c^T = b^T a^T.
// beta is always 0: OpenBLAS's small-matrix kernels, the fast path at our sizes, exist only for it.
void GemmTransB(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c) {
#ifdef COPAC_USE_OPENBLAS
  RowMajorSgemm("T", "N", static_cast<int>(a.rows()), static_cast<int>(b.rows()), static_cast<int>(a.cols()), a, b, c);
#else
  c.noalias() = a * b.transpose();
#endif
}

void GemmTransA(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c) {
#ifdef COPAC_USE_OPENBLAS
  RowMajorSgemm("N", "T", static_cast<int>(a.cols()), static_cast<int>(b.cols()), static_cast<int>(a.rows()), a, b, c);
#else
  c.noalias() = a.transpose() * b;
#endif
}

void Gemm(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b, Eigen::Ref<Matrix> c) {
#ifdef COPAC_USE_OPENBLAS
  if (c.cols() % 16 == 0) {
    RowMajorSgemm("N", "N", static_cast<int>(a.rows()), static_cast<int>(b.cols()), static_cast<int>(a.cols()), a, b,
                  c);
    return;
  }
#endif
  c.noalias() = a * b;
}

}  // namespace copac::nn
