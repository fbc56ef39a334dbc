// NDT point-to-distribution factor (Magnusson 2009, ch. 6.2) against an NdtMap.
//
// Hot-loop design (measured on the hdl32 pair, see BENCHMARK.md): for a point y = R p (q = y + t)
// and a Gaussian (mean mu, inverse covariance C) with x = q - mu, c = C x, the weight w = -d1 d2
// exp(-d2/2 x^T c) and the cost d1 exp(...), the Newton terms of optimizer.hpp are
//   Gauss-Newton part   w J^T C J,  gradient J^T (w c),  second-order part from b = w c,
//   rank-one part      -w d2 j j^T  with j = J^T c = [y x c ; c].
// Everything except the rank-one part is bilinear in y once x = y + (t - mu) is substituted, so it
// depends on y only through the per-Gaussian weighted moments s0 = sum w, s1 = sum w y,
// s2 = sum w y y^T. The point loop therefore adds 10 moments per (point, Gaussian) pair plus the
// 21-entry rank-one term, and each chunk folds the moments of the Gaussians it touched into H and g
// once (first-touch order: deterministic for any thread count).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

#include "fast_exp.hpp"
#include "ndt_map_impl.hpp"
#include "optimizer.hpp"
#include "reduction.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

// Score constants of the Gaussian + uniform-outlier mixture (Magnusson 2009, eq. 6.8; PCL's
// formulas): c1 = 10 (1 - outlier_ratio), c2 = outlier_ratio / resolution^3.
struct NdtConstants {
  double d1, d2;
  NdtConstants(double resolution_m, double outlier_ratio) {
    const double c1 = 10.0 * (1.0 - outlier_ratio);
    const double c2 = outlier_ratio / (resolution_m * resolution_m * resolution_m);
    const double d3 = -std::log(c2);
    d1 = -std::log(c1 + c2) - d3;
    d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1);
  }
};

// The two chunk loops are compiled twice, for x86-64-v3 (AVX2 + FMA) and the baseline, and picked
// at load time by the CPU (GCC function multi-versioning; Eigen's data layout is that of the
// baseline build in both, so no ABI mix). Measured: ~N x fewer instructions per alignment.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(WEARMAP_NO_CLONES)
#define WEARMAP_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define WEARMAP_HOT_CLONES
#endif

// exp(-30) ~ 1e-13 of |d1|: Gaussians farther than that contribute nothing measurable.
constexpr double kMaxExponent = kExpNegMax;

struct Moments {
  double s0 = 0, s1[3] = {0, 0, 0}, s2[6] = {0, 0, 0, 0, 0, 0};  // s2: xx xy xz yy yz zz
};

// Per-thread moment slots, one per Gaussian of the map (kept between calls; every slot is zero
// outside a chunk), and the Gaussians the current chunk touched.
struct Scratch {
  std::vector<Moments> moments;
  std::vector<int> touched;
};
thread_local Scratch tl_scratch;

// Adds the moment terms of one Gaussian (mean mu, icov u) to acc: H_vv += s0 C, H_wv += [s1]x C,
// H_ww += sum w [y]x C [y]x^T, g_v += C (s1 + s0 d), g_w += sum w y x C y + s1 x C d with d = t - mu,
// and for the full Hessian the second-order part (P + P^T)/2 - tr(P) I, P = (s2 + s1 d^T) C.
void fold(const Moments& m, const NdtGaussian& G, const Eigen::Vector3d& t, bool full, Linearization& acc) {
  const double* u = G.icov;
  const double cxx = u[0], cxy = u[1], cxz = u[2], cyy = u[3], cyz = u[4], czz = u[5];
  const double s00 = m.s2[0], s01 = m.s2[1], s02 = m.s2[2], s11 = m.s2[3], s12 = m.s2[4], s22 = m.s2[5];
  const double* s1 = m.s1;
  Matrix6d& H = acc.H;
  H(0, 0) += cyy * s22 - 2 * cyz * s12 + czz * s11;
  H(0, 1) += -cxy * s22 + cxz * s12 + cyz * s02 - czz * s01;
  H(0, 2) += cxy * s12 - cxz * s11 - cyy * s02 + cyz * s01;
  H(1, 1) += cxx * s22 - 2 * cxz * s02 + czz * s00;
  H(1, 2) += -cxx * s12 + cxy * s02 + cxz * s01 - cyz * s00;
  H(2, 2) += cxx * s11 - 2 * cxy * s01 + cyy * s00;
  const double Cm[3][3] = {{cxx, cxy, cxz}, {cxy, cyy, cyz}, {cxz, cyz, czz}};
  for (int j = 0; j < 3; ++j) {  // [s1]x C, column j = s1 x C_j
    H(0, 3 + j) += s1[1] * Cm[2][j] - s1[2] * Cm[1][j];
    H(1, 3 + j) += s1[2] * Cm[0][j] - s1[0] * Cm[2][j];
    H(2, 3 + j) += s1[0] * Cm[1][j] - s1[1] * Cm[0][j];
  }
  H(3, 3) += m.s0 * cxx, H(3, 4) += m.s0 * cxy, H(3, 5) += m.s0 * cxz;
  H(4, 4) += m.s0 * cyy, H(4, 5) += m.s0 * cyz, H(5, 5) += m.s0 * czz;
  const Eigen::Vector3d d = t - G.mean;
  Eigen::Vector3d Cd, e;  // C d, and s1 + s0 d
  for (int i = 0; i < 3; ++i) {
    Cd(i) = Cm[i][0] * d.x() + Cm[i][1] * d.y() + Cm[i][2] * d.z();
    e(i) = s1[i] + m.s0 * d(i);
  }
  acc.g(0) += -cxy * s02 + cxz * s01 + cyz * (s11 - s22) + (czz - cyy) * s12 + s1[1] * Cd.z() - s1[2] * Cd.y();
  acc.g(1) += cxy * s12 + cxz * (s22 - s00) - cyz * s01 + (cxx - czz) * s02 + s1[2] * Cd.x() - s1[0] * Cd.z();
  acc.g(2) += cxy * (s00 - s11) - cxz * s12 + cyz * s02 + (cyy - cxx) * s01 + s1[0] * Cd.y() - s1[1] * Cd.x();
  for (int i = 0; i < 3; ++i) acc.g(3 + i) += Cm[i][0] * e.x() + Cm[i][1] * e.y() + Cm[i][2] * e.z();
  if (!full) return;
  const double S[3][3] = {{s00, s01, s02}, {s01, s11, s12}, {s02, s12, s22}};
  double A[3][3];  // s2 + s1 d^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A[i][j] = S[i][j] + s1[i] * d(j);
  double P[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P[i][j] = A[i][0] * Cm[0][j] + A[i][1] * Cm[1][j] + A[i][2] * Cm[2][j];
  const double tr = P[0][0] + P[1][1] + P[2][2];
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) H(i, j) += 0.5 * (P[i][j] + P[j][i]) - (i == j ? tr : 0.0);
}

struct Kernel {
  const NdtMap::Impl& map;
  const std::vector<Eigen::Vector3d>& source;
  NdtConstants k;
  int num_offsets;
  uint64_t offset_keys[27];
  bool full;

  // The (point, Gaussian) pairs of point q within reach (exponent a <= kMaxExponent): Gaussian
  // index, c = C x and a = d2/2 x^T c; returns their number. No lambdas here or in the chunk loops:
  // GCC does not inline a lambda into a target clone, and the loop would lose AVX2/FMA.
  struct Pair {
    int gi;
    double c[3], a;
  };
  WEARMAP_INLINE int gather(const Eigen::Vector3d& q, Pair* pairs) const {
    const double f[3] = {q.x() * map.inv_resolution, q.y() * map.inv_resolution, q.z() * map.inv_resolution};
    constexpr double kLimit = NdtMap::Impl::kBias - 2;
    if (!(std::abs(f[0]) < kLimit && std::abs(f[1]) < kLimit && std::abs(f[2]) < kLimit)) return 0;
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = int(f[a]) - (f[a] < int(f[a]));  // floor
    const uint64_t key = NdtMap::Impl::pack(Eigen::Vector3i(c[0], c[1], c[2]));
    // Candidates: from the voxel's neighbour list in the usual case (the point lies in a mapped
    // voxel), else (an empty voxel next to mapped ones) by looking the neighbours up.
    int32_t candidates[27];
    int n = 0;
    if (const NdtMap::Impl::Slot* slot = map.find_slot(key)) {
      if (num_offsets == 1) {
        candidates[n++] = slot->gaussian;
      } else {
        const int32_t* nb = map.neighbors[slot->voxel].data();
        std::copy(nb, nb + num_offsets, candidates);
        n = num_offsets;
      }
    } else {
      for (int o = 1; o < num_offsets; ++o) candidates[n++] = map.find_gaussian_key(key + offset_keys[o]);
    }
    int np = 0;
    for (int m = 0; m < n; ++m) {
      const int gi = candidates[m];
      if (gi < 0) continue;
      const NdtGaussian& G = map.gaussians[gi];
      const double x0 = q.x() - G.mean.x(), x1 = q.y() - G.mean.y(), x2 = q.z() - G.mean.z();
      const double* u = G.icov;
      Pair& p = pairs[np];
      p.c[0] = u[0] * x0 + u[1] * x1 + u[2] * x2;
      p.c[1] = u[1] * x0 + u[3] * x1 + u[4] * x2;
      p.c[2] = u[2] * x0 + u[4] * x1 + u[5] * x2;
      p.a = 0.5 * k.d2 * (x0 * p.c[0] + x1 * p.c[1] + x2 * p.c[2]);
      p.gi = gi;
      np += p.a <= kMaxExponent;
    }
    return np;
  }

  // Point score -d1 exp(-d2/2 x^T C x) (eq. 6.9); we minimize its negative: cost d1 e (d1 < 0).
  WEARMAP_HOT_CLONES void cost_chunk(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t begin,
                                     size_t end, Linearization& acc) const {
    Pair pairs[27];
    for (size_t i = begin; i < end; ++i) {
      const int np = gather(R * source[i] + t, pairs);
      if (np == 0) continue;
      for (int m = 0; m < np; ++m) acc.cost += k.d1 * exp_neg(pairs[m].a);
      ++acc.num_valid;
    }
  }

  WEARMAP_HOT_CLONES void linearize_chunk(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t begin,
                                          size_t end, Linearization& acc) const {
    Scratch& sc = tl_scratch;
    if (sc.moments.size() < map.gaussians.size()) sc.moments.resize(map.gaussians.size());
    Moments* moments = sc.moments.data();
    double r[21] = {};  // rank-one part, upper triangle of the 6x6 row by row
    Pair pairs[27];
    double wts[27];
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d y = R * source[i];
      const int np = gather(y + t, pairs);
      if (np == 0) continue;
      for (int m = 0; m < np; ++m) wts[m] = exp_neg(pairs[m].a);
      for (int m = 0; m < np; ++m) {
        const Pair& p = pairs[m];
        const double e = wts[m];
        const double w = -k.d1 * k.d2 * e;  // > 0
        acc.cost += k.d1 * e;
        Moments& mo = moments[p.gi];
        if (mo.s0 == 0.0) sc.touched.push_back(p.gi);
        const double wx = w * y.x(), wy = w * y.y(), wz = w * y.z();
        mo.s0 += w;
        mo.s1[0] += wx, mo.s1[1] += wy, mo.s1[2] += wz;
        mo.s2[0] += wx * y.x(), mo.s2[1] += wx * y.y(), mo.s2[2] += wx * y.z();
        mo.s2[3] += wy * y.y(), mo.s2[4] += wy * y.z(), mo.s2[5] += wz * y.z();
        if (!full) continue;
        const double* c = p.c;
        const double j[6] = {y.y() * c[2] - y.z() * c[1], y.z() * c[0] - y.x() * c[2], y.x() * c[1] - y.y() * c[0],
                             c[0], c[1], c[2]};
        const double wd = w * k.d2;
        int n = 0;
        for (int a = 0; a < 6; ++a) {
          const double wj = wd * j[a];
          for (int b = a; b < 6; ++b) r[n++] -= wj * j[b];
        }
      }
      ++acc.num_valid;
    }
    int n = 0;
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) acc.H(a, b) += r[n++];
    for (const int gi : sc.touched) {
      fold(moments[gi], map.gaussians[gi], t, full, acc);
      moments[gi] = Moments{};
    }
    sc.touched.clear();
  }
};

}  // namespace

RegistrationResult align_ndt(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& s) {
  if (s.neighbors != 1 && s.neighbors != 7 && s.neighbors != 27)
    throw usage_error("neighbors", "must be 1, 7 or 27, got " + std::to_string(s.neighbors));
  if (!(s.outlier_ratio > 0.0 && s.outlier_ratio < 1.0)) throw usage_error("outlier_ratio", "must be in (0, 1)");
  if (s.num_threads < 1) throw usage_error("num_threads", "must be >= 1");
  const NdtMap::Impl& map = target.impl();
  Kernel kernel{map, source, NdtConstants(map.settings.resolution_m, s.outlier_ratio), s.neighbors, {},
                s.ndt_full_hessian};
  for (int o = 0; o < 27; ++o) kernel.offset_keys[o] = NdtMap::Impl::pack_offset(NdtMap::Impl::kNeighborOffsets[o]);
  const std::unique_ptr<tbb::task_arena> arena = make_arena(s.num_threads);

  auto linearize = [&](const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    return reduce_chunks(source.size(), arena.get(), [&](size_t begin, size_t end, Linearization& acc) {
      kernel.linearize_chunk(R, t, begin, end, acc);
    });
  };
  auto cost_only = [&](const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    return reduce_chunks(source.size(), arena.get(), [&](size_t begin, size_t end, Linearization& acc) {
      kernel.cost_chunk(R, t, begin, end, acc);
    });
  };
  return optimize(T_init, s, source.size(), linearize, cost_only);
}

}  // namespace wearmap
