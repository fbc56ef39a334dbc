#pragma once
// Round half away from zero (std::round) without the libm call, for per-point and per-pixel loops:
// exact for |x| < 2^62 (x - trunc(x) is exact in double); NaN and huge values take std::round's
// answer.
#include <cmath>
#include <cstdint>

namespace wearmap {

inline double round_half_away(double x) {
  if (!(std::abs(x) < 4e18)) return std::round(x);
  const int64_t i = static_cast<int64_t>(x);
  const double d = x - static_cast<double>(i);
  return static_cast<double>(i + (d >= 0.5) - (d <= -0.5));
}

}  // namespace wearmap
