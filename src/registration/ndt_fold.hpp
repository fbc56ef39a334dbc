#pragma once
// The per-Gaussian moments of the NDT factor and their fold into H and g (private to
// src/registration; used by ndt_factor.cpp). The point loop adds, per (point, Gaussian) pair, the
// weighted moments s0 = sum w, s1 = sum w y, s2 = sum w y y^T; fold() turns one Gaussian's moments
// into its Newton terms. Templated on the lane type: double, or v4d for four Gaussians at once.
#include "fast_exp.hpp"

namespace wearmap {
namespace detail {

struct Moments {
  double s0 = 0, s1[3] = {0, 0, 0}, s2[6] = {0, 0, 0, 0, 0, 0};  // s2: xx xy xz yy yz zz
};

// Upper triangle of the 6x6 row by row (the order of the rank-one accumulators too).
template <class T>
struct FoldAcc {
  T H[21], g[6];
};
constexpr int upper(int p, int q) { return p * 6 - p * (p - 1) / 2 + (q - p); }

// Adds the moment terms of one Gaussian (mean mu, icov u) to acc: H_vv += s0 C, H_wv += [s1]x C,
// H_ww += sum w [y]x C [y]x^T, g_v += C (s1 + s0 d), g_w += sum w y x C y + s1 x C d with d = t - mu,
// and for the full Hessian the second-order part (P + P^T)/2 - tr(P) I, P = (s2 + s1 d^T) C.
// T is double or v4d (four Gaussians per lane set); the arithmetic is the same either way.
template <class T>
WEARMAP_INLINE void fold(const T& s0, const T* s1, const T* s2, const T* mean, const T* u, const double* t,
                         bool full, FoldAcc<T>& acc) {
  const T cxx = u[0], cxy = u[1], cxz = u[2], cyy = u[3], cyz = u[4], czz = u[5];
  const T s00 = s2[0], s01 = s2[1], s02 = s2[2], s11 = s2[3], s12 = s2[4], s22 = s2[5];
  T* H = acc.H;
  H[upper(0, 0)] += cyy * s22 - 2 * cyz * s12 + czz * s11;
  H[upper(0, 1)] += -cxy * s22 + cxz * s12 + cyz * s02 - czz * s01;
  H[upper(0, 2)] += cxy * s12 - cxz * s11 - cyy * s02 + cyz * s01;
  H[upper(1, 1)] += cxx * s22 - 2 * cxz * s02 + czz * s00;
  H[upper(1, 2)] += -cxx * s12 + cxy * s02 + cxz * s01 - cyz * s00;
  H[upper(2, 2)] += cxx * s11 - 2 * cxy * s01 + cyy * s00;
  const T Cm[3][3] = {{cxx, cxy, cxz}, {cxy, cyy, cyz}, {cxz, cyz, czz}};
  for (int j = 0; j < 3; ++j) {  // [s1]x C, column j = s1 x C_j
    H[upper(0, 3 + j)] += s1[1] * Cm[2][j] - s1[2] * Cm[1][j];
    H[upper(1, 3 + j)] += s1[2] * Cm[0][j] - s1[0] * Cm[2][j];
    H[upper(2, 3 + j)] += s1[0] * Cm[1][j] - s1[1] * Cm[0][j];
  }
  H[upper(3, 3)] += s0 * cxx, H[upper(3, 4)] += s0 * cxy, H[upper(3, 5)] += s0 * cxz;
  H[upper(4, 4)] += s0 * cyy, H[upper(4, 5)] += s0 * cyz, H[upper(5, 5)] += s0 * czz;
  T d[3], Cd[3], e[3];  // d = t - mu, C d, and s1 + s0 d
  for (int i = 0; i < 3; ++i) d[i] = t[i] - mean[i];
  for (int i = 0; i < 3; ++i) {
    Cd[i] = Cm[i][0] * d[0] + Cm[i][1] * d[1] + Cm[i][2] * d[2];
    e[i] = s1[i] + s0 * d[i];
  }
  acc.g[0] += -cxy * s02 + cxz * s01 + cyz * (s11 - s22) + (czz - cyy) * s12 + s1[1] * Cd[2] - s1[2] * Cd[1];
  acc.g[1] += cxy * s12 + cxz * (s22 - s00) - cyz * s01 + (cxx - czz) * s02 + s1[2] * Cd[0] - s1[0] * Cd[2];
  acc.g[2] += cxy * (s00 - s11) - cxz * s12 + cyz * s02 + (cyy - cxx) * s01 + s1[0] * Cd[1] - s1[1] * Cd[0];
  for (int i = 0; i < 3; ++i) acc.g[3 + i] += Cm[i][0] * e[0] + Cm[i][1] * e[1] + Cm[i][2] * e[2];
  if (!full) return;
  const T S[3][3] = {{s00, s01, s02}, {s01, s11, s12}, {s02, s12, s22}};
  T A[3][3];  // s2 + s1 d^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A[i][j] = S[i][j] + s1[i] * d[j];
  T P[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P[i][j] = A[i][0] * Cm[0][j] + A[i][1] * Cm[1][j] + A[i][2] * Cm[2][j];
  const T tr = P[0][0] + P[1][1] + P[2][2];
  for (int i = 0; i < 3; ++i) {
    H[upper(i, i)] += P[i][i] - tr;
    for (int j = i + 1; j < 3; ++j) H[upper(i, j)] += 0.5 * (P[i][j] + P[j][i]);
  }
}

}  // namespace detail
}  // namespace wearmap
