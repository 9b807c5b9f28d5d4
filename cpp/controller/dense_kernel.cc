#include "controller/dense_kernel.h"

#include <algorithm>
#include <type_traits>

namespace copac::controller {
namespace {

using Eigen::Index;
// One vector of outputs is one SIMD register: 16 floats with AVX-512, 8 with AVX2, 4 with NEON
// (Eigen's packet for the build's instruction set); narrower ones carry the last outputs of a
// layer whose width is not a multiple of it.
template <int L>
using Lanes = Eigen::Array<float, 1, L>;
constexpr int kLanes = Eigen::internal::packet_traits<float>::size;
// A block is 4 rows x 4 vectors of outputs, or 8 rows x up to 2 for narrow layers: 16
// accumulators plus the weight vectors, within the 32 vector registers of AVX-512 and NEON.
constexpr int kBlockChunks = 4;

// Stores a vector of pre-activations z, with the bias already in it: the identity and ReLU as it
// stores (inlined: a call per vector costs as much as its arithmetic), the others marked for
// Finish, so that their code (exp, tanh) is not copied into every block.
template <class V>
EIGEN_ALWAYS_INLINE void Store(Act act, const V& z, float* y, float* pre) {
  if (pre) Eigen::Map<V>{pre} = z;
  Eigen::Map<V> out{y};
  if (act == Act::kRelu) {
    out = z.max(0.0f);
  } else {
    out = z;
  }
}

// The activations Store leaves to a second pass over the block's outputs (still in L1).
void Finish(Act act, Index n, Index m, float* y, Index ldy) {
  if (act != Act::kTanh && act != Act::kSilu) return;
  for (Index r = 0; r < n; ++r) {
    Eigen::Map<Eigen::ArrayXf> z(y + r * ldy, m);
    if (act == Act::kTanh) {
      z = z.tanh();
    } else {
      z = z / (1.0f + (-z).exp());
    }
  }
}

// R rows x C vectors of L outputs starting at output column `col`: the accumulators stay in
// registers across the inner dimension, each weight vector loaded once for the R rows.
template <int R, int C, int L>
void Block(const float* x, Index ldx, Index k, const float* wt, Index ldw, Index col, const float* bias, Act act,
           float* y, Index ldy, float* pre) {
  Lanes<L> acc[R][C];
  for (int c = 0; c < C; ++c) {
    const Lanes<L> b = bias ? Lanes<L>(Eigen::Map<const Lanes<L>>(bias + col + c * L)) : Lanes<L>::Zero();
    for (int r = 0; r < R; ++r) acc[r][c] = b;
  }
  // With few accumulators (R x C < 8) each would wait on its own previous multiply-add: a second
  // set over the odd inputs doubles the independent chains, summed at the end.
  constexpr int kSets = R * C < 8 ? 2 : 1;
  Lanes<L> odd[R][C];
  if constexpr (kSets == 2) {
    for (int r = 0; r < R; ++r) {
      for (int c = 0; c < C; ++c) odd[r][c] = Lanes<L>::Zero();
    }
  }
  Index j = 0;
  for (; j + kSets <= k; j += kSets) {
    const float* w = wt + j * ldw + col;
    Lanes<L> wc[C];
    for (int c = 0; c < C; ++c) wc[c] = Eigen::Map<const Lanes<L>>(w + c * L);
    for (int r = 0; r < R; ++r) {
      const float xv = x[r * ldx + j];
      for (int c = 0; c < C; ++c) acc[r][c] += xv * wc[c];
    }
    if constexpr (kSets == 2) {
      for (int c = 0; c < C; ++c) wc[c] = Eigen::Map<const Lanes<L>>(w + ldw + c * L);
      for (int r = 0; r < R; ++r) {
        const float xv = x[r * ldx + j + 1];
        for (int c = 0; c < C; ++c) odd[r][c] += xv * wc[c];
      }
    }
  }
  if constexpr (kSets == 2) {
    if (j < k) {
      const float* w = wt + j * ldw + col;
      for (int r = 0; r < R; ++r) {
        for (int c = 0; c < C; ++c) acc[r][c] += x[r * ldx + j] * Eigen::Map<const Lanes<L>>(w + c * L);
      }
    }
    for (int r = 0; r < R; ++r) {
      for (int c = 0; c < C; ++c) acc[r][c] += odd[r][c];
    }
  }
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      const Index at = r * ldy + col + c * L;
      Store(act, acc[r][c], y + at, pre ? pre + at : nullptr);
    }
  }
}

// x.row(r) . w over k entries, in vectors of 16 then one by one.
inline float Dot(const float* x, const float* w, Index k) {
  Lanes<kLanes> acc = Lanes<kLanes>::Zero();
  Index j = 0;
  for (; j + kLanes <= k; j += kLanes)
    acc += Eigen::Map<const Lanes<kLanes>>(x + j) * Eigen::Map<const Lanes<kLanes>>(w + j);
  float sum = acc.sum();
  for (; j < k; ++j) sum += x[j] * w[j];
  return sum;
}

// R rows x the single output column `col` (the last ones of a layer narrower than 4, such as
// a critic's value): a dot product per row when w is one contiguous column, else a strided sum.
template <int R>
void Column(const float* x, Index ldx, Index k, const float* wt, Index ldw, Index col, const float* bias, Act act,
            float* y, Index ldy, float* pre) {
  for (int r = 0; r < R; ++r) {
    Lanes<1> z;
    const float b = bias ? bias[col] : 0.0f;
    if (ldw == 1) {
      z(0) = b + Dot(x + r * ldx, wt, k);
    } else {
      // four partial sums: independent chains
      float sum[4] = {b, 0.0f, 0.0f, 0.0f};
      Index j = 0;
      for (; j + 4 <= k; j += 4) {
        for (int q = 0; q < 4; ++q) sum[q] += x[r * ldx + j + q] * wt[(j + q) * ldw + col];
      }
      for (; j < k; ++j) sum[0] += x[r * ldx + j] * wt[j * ldw + col];
      z(0) = (sum[0] + sum[1]) + (sum[2] + sum[3]);
    }
    Store(act, z, y + r * ldy + col, pre ? pre + r * ldy + col : nullptr);
  }
}

// R rows x all m outputs, in blocks of at most C vectors.
template <int R, int C>
void Rows(const float* x, Index ldx, Index k, const float* wt, Index ldw, Index m, const float* bias, Act act, float* y,
          Index ldy, float* pre) {
  static_assert(C == 2 || C == 4, "blocks of 2 or 4 vectors");
  Index col = 0;
  for (; col + C * kLanes <= m; col += C * kLanes) Block<R, C, kLanes>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
  switch ((m - col) / kLanes) {
    case 3:
      if constexpr (C == 4) Block<R, 3, kLanes>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
      break;
    case 2:
      if constexpr (C == 4) Block<R, 2, kLanes>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
      break;
    case 1: Block<R, 1, kLanes>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre); break;
    default: break;
  }
  col += (m - col) / kLanes * kLanes;
  if constexpr (kLanes > 8) {
    if (m - col >= 8) {
      Block<R, 1, 8>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
      col += 8;
    }
  }
  if constexpr (kLanes > 4) {
    if (m - col >= 4) {
      Block<R, 1, 4>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
      col += 4;
    }
  }
  for (; col < m; ++col) Column<R>(x, ldx, k, wt, ldw, col, bias, act, y, ldy, pre);
}

}  // namespace

void DenseProduct(const float* x, Index ldx, Index n, Index k, const float* w, Index ldw, Index m, const float* bias,
                  Act act, float* y, Index ldy, float* pre) noexcept {
  auto rows = [&](auto block, Index r) {
    constexpr int R = decltype(block)::value;
    // 8-row blocks only for narrow layers (2 vectors): 16 accumulators either way
    Rows<R, R == 8 ? 2 : kBlockChunks>(x + r * ldx, ldx, k, w, ldw, m, bias, act, y + r * ldy, ldy,
                                       pre ? pre + r * ldy : nullptr);
  };
  Index r = 0;
  // narrow layers take 8 rows at a time: enough independent accumulators to hide the latency
  if (m <= 2 * kLanes) {
    for (; r + 8 <= n; r += 8) rows(std::integral_constant<int, 8>(), r);
  }
  for (; r + 4 <= n; r += 4) rows(std::integral_constant<int, 4>(), r);
  for (; r + 2 <= n; r += 2) rows(std::integral_constant<int, 2>(), r);
  if (r < n) rows(std::integral_constant<int, 1>(), r);
  Finish(act, n, m, y, ldy);
}

}  // namespace copac::controller
