#pragma once
// Round half away from zero (std::round) and floor to an integer (std::floor) without the libm
// calls they are in the baseline x86-64 build (no SSE4.1), for per-point and per-pixel loops:
// exact for |x| < 2^62 (the truncation and x - trunc(x) are exact in double); NaN and huge values
// take std::round's / std::floor's answer.
#include <cmath>
#include <cstdint>

namespace wearmap {

inline double round_half_away(double x) {
  if (!(std::abs(x) < 4e18)) return std::round(x);
  const int64_t i = static_cast<int64_t>(x);
  const double d = x - static_cast<double>(i);
  return static_cast<double>(i + (d >= 0.5) - (d <= -0.5));
}

inline int64_t floor_i64(double x) {
  if (!(std::abs(x) < 4e18)) return static_cast<int64_t>(std::floor(x));
  const int64_t i = static_cast<int64_t>(x);  // truncates toward zero
  return i - (static_cast<double>(i) > x);
}

}  // namespace wearmap
