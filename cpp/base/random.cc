#include "base/random.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace copac {

void FillStandardNormal(Rng& rng, float* data, long n) {
  constexpr double kTwoPi = 6.283185307179586;
  for (long i = 0; i < n; i += 2) {
    // u1 in (0, 1] so that log(u1) is finite
    const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
    const double u2 = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
    const double r = std::sqrt(-2.0 * std::log(u1));
    data[i] = static_cast<float>(r * std::cos(kTwoPi * u2));
    if (i + 1 < n) data[i + 1] = static_cast<float>(r * std::sin(kTwoPi * u2));
  }
}

std::string SaveRng(const Rng& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

Rng LoadRng(const std::string& text, const std::string& context) {
  std::istringstream in(text);
  Rng rng;
  in >> rng;
  if (!in) throw std::runtime_error(context + ": unreadable random-engine state");
  return rng;
}

}  // namespace copac
