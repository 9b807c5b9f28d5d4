// Lesion masks chosen by an injury seed. Orders are drawn once per seed, so lesions of
// different sizes from one seed are nested.
#pragma once

#include <cstdint>
#include <vector>

namespace copac::brain {

// A permutation of [0, n) drawn from `seed` (Fisher-Yates on mt19937_64, reproducible
// across platforms).
std::vector<int> SeededPermutation(int n, uint64_t seed);

// How many of n items a lesion of fraction p removes: floor(p * n). Throws
// std::invalid_argument unless p is in [0, 1].
int LesionCount(double p, int n);

}  // namespace copac::brain
