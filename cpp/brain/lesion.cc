#include "brain/lesion.h"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "base/random.h"

namespace copac::brain {

std::vector<int> SeededPermutation(int n, uint64_t seed) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  copac::Rng rng(seed);
  for (int i = n - 1; i > 0; --i) {
    const int j = static_cast<int>(copac::UniformIndex(rng, static_cast<uint64_t>(i) + 1));
    std::swap(order[i], order[j]);
  }
  return order;
}

int LesionCount(double p, int n) {
  if (!(p >= 0.0 && p <= 1.0)) {
    throw std::invalid_argument("lesion fraction should be in [0, 1], got " + std::to_string(p));
  }
  // a small tolerance so that 0.5 * 1024 is 512 even after rounding in p
  return static_cast<int>(std::floor(p * n + 1e-9));
}

}  // namespace copac::brain
