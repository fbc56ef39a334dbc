#pragma once
// exp(-a) for 0 <= a <= kExpNegMax, inline and branch-free, for the NDT hot loop (glibc's exp was
// 20% of an alignment and cannot be inlined into the loop's AVX2 clone): 2^n e^r with
// n = round(-a / ln 2) and |r| <= ln(2)/2 (Cody-Waite split of ln 2), e^r by its Taylor polynomial
// to degree 12 (truncation < 0.347^13 / 13! = 1.8e-16 relative). Checked against std::exp in
// tests/registration/test_ndt_map.cpp.
#include <cstdint>
#include <cstring>

#if defined(__GNUC__)
#define WEARMAP_INLINE __attribute__((always_inline)) inline
#else
#define WEARMAP_INLINE inline
#endif

namespace wearmap {

inline constexpr double kExpNegMax = 30.0;

WEARMAP_INLINE double exp_neg(double a) {
  constexpr double kLog2e = 1.4426950408889634, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10, kRound = 6755399441055744.0;  // 1.5 * 2^52
  const double n = (-a * kLog2e + kRound) - kRound;  // round to nearest
  const double r = (-a - n * kLn2Hi) - n * kLn2Lo;
  constexpr double kInvFact[12] = {1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0,
                                   1.0 / 5040.0,     1.0 / 720.0,     1.0 / 120.0,    1.0 / 24.0,
                                   1.0 / 6.0,        0.5,             1.0,            1.0};
  double p = 1.0 / 479001600.0;  // 1/12!
  for (const double c : kInvFact) p = p * r + c;
  const uint64_t bits = uint64_t(int64_t(n) + 1023) << 52;  // 2^n, n in [-44, 0]
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

// Four lanes at once (GCC/Clang vector extensions: AVX2 in an x86-64-v3 clone, two SSE2 halves
// otherwise). Same reduction and polynomial; 2^n from the bits of the rounding sum. Always inlined,
// so the -Wpsabi note about passing 32-byte vectors without AVX does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));

WEARMAP_INLINE v4d exp_neg(v4d a) {
  constexpr double kLog2e = 1.4426950408889634, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10, kRound = 6755399441055744.0;
  const v4d round = {kRound, kRound, kRound, kRound};
  const v4d t = -a * kLog2e + round;  // n + 1.5 * 2^52: its low mantissa bits are n
  const v4d n = t - round;
  const v4d r = (-a - n * kLn2Hi) - n * kLn2Lo;
  constexpr double kInvFact[12] = {1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0,
                                   1.0 / 5040.0,     1.0 / 720.0,     1.0 / 120.0,    1.0 / 24.0,
                                   1.0 / 6.0,        0.5,             1.0,            1.0};
  v4d p = r * 0.0 + 1.0 / 479001600.0;
  for (const double c : kInvFact) p = p * r + c;
  const v4i bits = (((v4i)t - (v4i)round) + 1023) << 52;
  return p * (v4d)bits;
}

}  // namespace wearmap
