// Random numbers for every layer (lesion orders, learners): one engine per object, standard normals drawn in pairs
// (Box-Muller) so that the stream depends only on the engine's state, which checkpoints save.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace copac {

using Rng = std::mt19937_64;

// Fills data[0..n) with independent N(0, 1) samples.
void FillStandardNormal(Rng& rng, float* data, long n);

// A uniform integer in [0, n), without the implementation-defined std distributions.
inline uint64_t UniformIndex(Rng& rng, uint64_t n) {
  // Lemire's multiply-shift; the bias for n << 2^64 is negligible for sampling minibatches
  return static_cast<uint64_t>((static_cast<unsigned __int128>(rng()) * n) >> 64);
}

// A uniform float in [0, 1).
inline float UniformFloat(Rng& rng) { return static_cast<float>(rng() >> 40) * (1.0f / 16777216.0f); }

std::string SaveRng(const Rng& rng);
// Throws std::runtime_error naming `context` if the text is not an engine state.
Rng LoadRng(const std::string& text, const std::string& context);

}  // namespace copac
