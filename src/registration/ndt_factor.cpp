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
#include "ndt_fold.hpp"
#include "ndt_map_impl.hpp"
#include "ndt_stage.hpp"
#include "optimizer.hpp"
#include "reduction.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

using detail::FoldAcc;
using detail::Moments;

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
// baseline build in both, so no ABI mix). With the moments, the neighbour lists and the batches,
// callgrind counted 43.9 M instructions per hdl32 alignment with 1 neighbour (was 103 M) and 104.6 M
// with 7 (was 206 M) in session 2; with the staged points, the one-neighbour batches and the vector
// fold, 41.0 M with 1 and 52.4 M with 7 (incl. the warm-up) in session 4 (BENCHMARK.md).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(WEARMAP_NO_CLONES)
#define WEARMAP_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define WEARMAP_HOT_CLONES
#endif

// exp(-30) ~ 1e-13 of |d1|: Gaussians farther than that contribute nothing measurable.
constexpr double kMaxExponent = kExpNegMax;


// Per-thread moment slots, one per Gaussian of the map (kept between calls; every slot is zero
// outside a chunk), and the Gaussians the current chunk touched.
struct Scratch {
  std::vector<Moments> moments;
  std::vector<int> touched;
};
thread_local Scratch tl_scratch;


// A batch of (point, Gaussian) pairs in structure-of-arrays form, so that the per-pair algebra
// runs four pairs per instruction (v4d). Filled point by point, processed when nearly full.
constexpr int kBatch = 128, kBatchCap = kBatch + 28;  // room for one more point's 27 pairs + padding
struct Batch {
  alignas(32) double y[3][kBatchCap], x[3][kBatchCap], u[6][kBatchCap], c[3][kBatchCap], e[kBatchCap];
  int32_t gi[kBatchCap], point[kBatchCap];
  int n = 0, points = 0;
  uint64_t last_key = NdtMap::Impl::kEmpty;  // the last looked-up voxel and its slot
  const NdtMap::Impl::Slot* last_slot = nullptr;
};
thread_local Batch tl_batch;

// Stands in for a missing Gaussian: 1e30 m away with unit inverse covariance, so exp(-d2/2 x^T C x)
// is exactly 0 for any point within the key range (|q| < 2^20 voxels), and x^T C x (~3e60) stays finite.
const NdtGaussian kNoGaussian{Eigen::Vector3d(1e30, 1e30, 1e30), {1, 0, 0, 1, 0, 1}};

// Points staged for gathering: their rotated and moved positions and voxel keys.
constexpr int kStage = 16;
struct Stage {
  alignas(32) double y[3][kStage], q[3][kStage];
  alignas(32) uint64_t key[kStage];
  int n = 0, pos = 0;
};

WEARMAP_INLINE v4d load4(const double* p) { return *reinterpret_cast<const v4d*>(p); }
WEARMAP_INLINE void store4(double* p, v4d v) { *reinterpret_cast<v4d*>(p) = v; }

struct Kernel {
  const NdtMap::Impl& map;
  const std::vector<Eigen::Vector3d>& source;
  NdtConstants k;
  int num_offsets;
  uint64_t offset_keys[27];
  bool full;

  // Stages points first..first+n-1: y = R p, q = y + t and the packed key of q's voxel (kEmpty when
  // out of the key range), four points per vector operation (the scalar floor and packing per
  // point were ~20% of an alignment's instructions). Floor and the conversion to integers use the
  // magic-number trick: M = 1.5 * 2^52 and |v| < 2^51 put v + M in [2^52, 2^53), where doubles
  // are the integers, so (v + M) - M is v rounded to the nearest integer and the low bits of v + M
  // minus those of M are that integer.
  WEARMAP_INLINE void stage(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t first, int n,
                            double* const y_out[3], double* const q_out[3], uint64_t* key_out) const {
    constexpr double kMagic = 6755399441055744.0, kLimit = NdtMap::Impl::kBias - 2;  // 1.5 * 2^52
    const v4d magic = {kMagic, kMagic, kMagic, kMagic}, one = {1.0, 1.0, 1.0, 1.0};
    const v4d biased = magic + double(NdtMap::Impl::kBias);
    const v4i magic_bits = (v4i)magic, empty = {-1, -1, -1, -1};
    for (int k = 0; k < n; k += 4) {
      alignas(32) double in[3][4];  // four points, transposed
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3d& pt = source[first + size_t(std::min(k + l, n - 1))];
        in[0][l] = pt.x(), in[1][l] = pt.y(), in[2][l] = pt.z();
      }
      const v4d p[3] = {load4(in[0]), load4(in[1]), load4(in[2])};
      v4i ok = ~v4i{};
      v4i ix[3];
      for (int a = 0; a < 3; ++a) {
        const v4d y = R(a, 0) * p[0] + R(a, 1) * p[1] + R(a, 2) * p[2];
        const v4d q = y + t(a);
        store4(y_out[a] + k, y), store4(q_out[a] + k, q);
        v4d f = q * map.inv_resolution;
        const v4i within = (f < kLimit) & (f > -kLimit);  // false for NaN
        ok &= within;
        f = within ? f : 0.0;
        const v4d r = (f + magic) - magic;             // nearest integer
        const v4d fl = r - (v4d)((v4i)one & (r > f));  // floor
        ix[a] = (v4i)(fl + biased) - magic_bits;       // floor + kBias, in [0, 2^21)
      }
      const v4i key = (ix[0] << 42) | (ix[1] << 21) | ix[2];
      const v4i masked = ok ? key : empty;
      for (int l = 0; l < 4; ++l) key_out[k + l] = uint64_t(masked[l]);
    }
  }

  // Appends the pairs of staged point k to b: candidates from the voxel's neighbour list in the usual
  // case (the point lies in a mapped voxel), else (an empty voxel next to mapped ones) by lookups.
  WEARMAP_INLINE void gather(const Stage& st, int k, Batch& b) const {
    const int pt = b.points++;
    const uint64_t key = st.key[k];
    if (key == NdtMap::Impl::kEmpty) return;
    int32_t looked_up[27];
    const int32_t* candidates = looked_up;
    int n = 0;
    // Consecutive points often share a voxel (the source is voxel-filtered, so spatially sorted).
    if (key != b.last_key) b.last_key = key, b.last_slot = map.find_slot(key);
    if (const NdtMap::Impl::Slot* slot = b.last_slot) {
      if (num_offsets == 1) {
        looked_up[n++] = slot->gaussian;
      } else {  // read in place: a copy of the list was a memmove call per point (~6% of the time)
        candidates = map.neighbors[slot->voxel].data();
        n = num_offsets;
      }
    } else {
      for (int o = 1; o < num_offsets; ++o) looked_up[n++] = map.find_gaussian_key(key + offset_keys[o]);
    }
    for (int m = 0; m < n; ++m) {
      const int gi = candidates[m];
      if (gi < 0) continue;
      const NdtGaussian& G = map.gaussians[gi];
      const int j = b.n++;
      for (int a = 0; a < 3; ++a) b.y[a][j] = st.y[a][k], b.x[a][j] = st.q[a][k] - G.mean(a);
      for (int a = 0; a < 6; ++a) b.u[a][j] = G.icov[a];
      b.gi[j] = gi;
      b.point[j] = pt;
    }
  }

  // Fills b with the pairs of points i, i+1, ... (staged kStage at a time; a stage may carry over
  // into the next batch) until b is nearly full or the chunk ends.
  WEARMAP_INLINE void fill(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t& i, size_t end,
                           Stage& st, Batch& b) const {
    b.n = b.points = 0;
    for (; i < end && b.n < kBatch; ++i) {
      if (st.pos == st.n) {
        st.n = int(std::min<size_t>(kStage, end - i)), st.pos = 0;
        double* const y[3] = {st.y[0], st.y[1], st.y[2]};
        double* const q[3] = {st.q[0], st.q[1], st.q[2]};
        stage(R, t, i, st.n, y, q, st.key);
      }
      gather(st, st.pos++, b);
    }
  }

  // One neighbour: pair j is point j of the batch, so the points are staged straight into it and
  // x = q - mean is formed in place. A point without a Gaussian gets kNoGaussian, whose weight is
  // exactly 0 (its exponent is far beyond kMaxExponent), so every later loop skips it unchanged.
  WEARMAP_INLINE void fill1(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t& i, size_t end,
                            Batch& b) const {
    const int n = int(std::min<size_t>(kBatch, end - i));
    double* const y[3] = {b.y[0], b.y[1], b.y[2]};
    double* const x[3] = {b.x[0], b.x[1], b.x[2]};
    alignas(32) uint64_t keys[kBatchCap];
    stage(R, t, i, n, y, x, keys);
    for (int j = 0; j < n; ++j) {
      const uint64_t key = keys[j];
      if (key == NdtMap::Impl::kEmpty)  // out of range or NaN: finite values, weight 0
        for (int a = 0; a < 3; ++a) b.y[a][j] = b.x[a][j] = 0.0;
      if (key != b.last_key) {
        b.last_key = key;
        b.last_slot = key == NdtMap::Impl::kEmpty ? nullptr : map.find_slot(key);
      }
      const int gi = b.last_slot ? b.last_slot->gaussian : -1;
      const NdtGaussian& G = gi >= 0 ? map.gaussians[gi] : kNoGaussian;
      for (int a = 0; a < 3; ++a) b.x[a][j] -= G.mean(a);
      for (int a = 0; a < 6; ++a) b.u[a][j] = G.icov[a];
      b.gi[j] = gi;
      b.point[j] = j;
    }
    b.n = b.points = n;
    i += size_t(n);
  }

  // c = C x, e = exp(-d2/2 x^T c) (0 beyond kMaxExponent and in the padding), four pairs at a time;
  // then the cost and the number of points with at least one pair. The cost is summed in four lanes
  // (a scalar sum over the pairs was one dependent add per pair: ~14% of an alignment's time); with
  // one neighbour pair j is point j, so the valid points are counted in the lanes too.
  WEARMAP_INLINE void evaluate(Batch& b, Linearization& acc) const {
    const int n4 = (b.n + 3) & ~3;
    for (int j = b.n; j < n4; ++j) {  // padding lanes: x = 0, masked below
      for (int a = 0; a < 3; ++a) b.y[a][j] = b.x[a][j] = 0.0;
      for (int a = 0; a < 6; ++a) b.u[a][j] = 0.0;
    }
    const double half_d2 = 0.5 * k.d2;
    const v4d zero = {0, 0, 0, 0};
    const v4i lane = {0, 1, 2, 3};
    v4d e_sum = zero;
    v4i valid = {0, 0, 0, 0};
    for (int j = 0; j < n4; j += 4) {
      const v4d x0 = load4(b.x[0] + j), x1 = load4(b.x[1] + j), x2 = load4(b.x[2] + j);
      const v4d u0 = load4(b.u[0] + j), u1 = load4(b.u[1] + j), u2 = load4(b.u[2] + j);
      const v4d u3 = load4(b.u[3] + j), u4 = load4(b.u[4] + j), u5 = load4(b.u[5] + j);
      const v4d c0 = u0 * x0 + u1 * x1 + u2 * x2;
      const v4d c1 = u1 * x0 + u3 * x1 + u4 * x2;
      const v4d c2 = u2 * x0 + u4 * x1 + u5 * x2;
      v4d a = half_d2 * (x0 * c0 + x1 * c1 + x2 * c2);
      const v4i within = (a <= kMaxExponent) & (lane + j < b.n);
      a = within ? a : kMaxExponent;  // keeps exp_neg in its domain; masked to 0 next
      const v4d e = (v4d)((v4i)exp_neg(a) & within);
      e_sum += e;
      valid -= (e != zero);  // a true lane is -1
      store4(b.c[0] + j, c0), store4(b.c[1] + j, c1), store4(b.c[2] + j, c2), store4(b.e + j, e);
    }
    acc.cost += k.d1 * ((e_sum[0] + e_sum[1]) + (e_sum[2] + e_sum[3]));
    if (num_offsets == 1) {
      acc.num_valid += size_t((valid[0] + valid[1]) + (valid[2] + valid[3]));
      return;
    }
    int last_point = -1;  // the pairs of a point are consecutive; branch-free: whether e is 0 is noise
    size_t count = 0;     // to the branch predictor (the branchy loop was ~12% of a DIRECT7 align)
    for (int j = 0; j < b.n; ++j) {
      const bool live = b.e[j] != 0.0;
      count += size_t(live & (b.point[j] != last_point));
      last_point = live ? b.point[j] : last_point;
    }
    acc.num_valid += count;
  }

  // Folds the moments of the Gaussians the chunk touched into acc, four Gaussians per lane set
  // (the last set padded with empty moments, which add exactly 0), and clears them.
  WEARMAP_INLINE void fold_touched(const Eigen::Vector3d& t, Linearization& acc) const {
    Scratch& sc = tl_scratch;
    const v4d zero = {0, 0, 0, 0};
    FoldAcc<v4d> f;
    for (auto& v : f.H) v = zero;
    for (auto& v : f.g) v = zero;
    const double tt[3] = {t.x(), t.y(), t.z()};
    const Moments empty;
    for (size_t i = 0; i < sc.touched.size(); i += 4) {
      alignas(32) double in[19][4];  // s0, s1 (3), s2 (6), mean (3), icov (6) of four Gaussians
      for (int l = 0; l < 4; ++l) {
        const bool real = i + l < sc.touched.size();
        const int gi = sc.touched[real ? i + l : i];
        const Moments& m = real ? sc.moments[gi] : empty;
        const NdtGaussian& G = map.gaussians[gi];
        in[0][l] = m.s0;
        for (int a = 0; a < 3; ++a) in[1 + a][l] = m.s1[a], in[10 + a][l] = G.mean(a);
        for (int a = 0; a < 6; ++a) in[4 + a][l] = m.s2[a], in[13 + a][l] = G.icov[a];
      }
      v4d v[19];
      for (int a = 0; a < 19; ++a) v[a] = load4(in[a]);
      const v4d &s0 = v[0], *s1 = v + 1, *s2 = v + 4, *mean = v + 10, *u = v + 13;
      detail::fold(s0, s1, s2, mean, u, tt, full, f);
    }
    for (const int gi : sc.touched) sc.moments[gi] = Moments{};
    sc.touched.clear();
    for (int p = 0, n = 0; p < 6; ++p)
      for (int q = p; q < 6; ++q, ++n) acc.H(p, q) += (f.H[n][0] + f.H[n][1]) + (f.H[n][2] + f.H[n][3]);
    for (int p = 0; p < 6; ++p) acc.g(p) += (f.g[p][0] + f.g[p][1]) + (f.g[p][2] + f.g[p][3]);
  }

  // Point score -d1 exp(-d2/2 x^T C x) (eq. 6.9); we minimize its negative: cost d1 e (d1 < 0).
  WEARMAP_HOT_CLONES void cost_chunk(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t begin,
                                     size_t end, Linearization& acc) const {
    Batch& b = tl_batch;
    b.last_key = NdtMap::Impl::kEmpty;
    Stage st;
    for (size_t i = begin; i < end;) {
      if (num_offsets == 1)
        fill1(R, t, i, end, b);
      else
        fill(R, t, i, end, st, b);
      evaluate(b, acc);
    }
  }

  WEARMAP_HOT_CLONES void linearize_chunk(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, size_t begin,
                                          size_t end, Linearization& acc) const {
    Scratch& sc = tl_scratch;
    if (sc.moments.size() < map.gaussians.size()) sc.moments.resize(map.gaussians.size());
    Moments* moments = sc.moments.data();
    Batch& b = tl_batch;
    b.last_key = NdtMap::Impl::kEmpty;  // the map may have changed since the last call
    const v4d zero = {0, 0, 0, 0};
    v4d r[21];  // rank-one part, upper triangle of the 6x6 row by row, per lane
    for (auto& v : r) v = zero;
    const double w_scale = -k.d1 * k.d2;  // w = -d1 d2 e > 0
    const double wd_scale = w_scale * k.d2;
    Stage st;
    for (size_t i = begin; i < end;) {
      if (num_offsets == 1)
        fill1(R, t, i, end, b);
      else
        fill(R, t, i, end, st, b);
      evaluate(b, acc);
      for (int j = 0; j < b.n; ++j) {  // moments: a scatter to the pair's Gaussian
        if (b.e[j] == 0.0) continue;
        const double w = w_scale * b.e[j];
        const double y0 = b.y[0][j], y1 = b.y[1][j], y2 = b.y[2][j];
        Moments& mo = moments[b.gi[j]];
        if (mo.s0 == 0.0) sc.touched.push_back(b.gi[j]);
        const double wx = w * y0, wy = w * y1, wz = w * y2;
        mo.s0 += w;
        mo.s1[0] += wx, mo.s1[1] += wy, mo.s1[2] += wz;
        mo.s2[0] += wx * y0, mo.s2[1] += wx * y1, mo.s2[2] += wx * y2;
        mo.s2[3] += wy * y1, mo.s2[4] += wy * y2, mo.s2[5] += wz * y2;
      }
      if (!full) continue;
      const int n4 = (b.n + 3) & ~3;
      for (int j = 0; j < n4; j += 4) {  // rank-one part -w d2 j j^T, j = [y x c; c]
        const v4d y0 = load4(b.y[0] + j), y1 = load4(b.y[1] + j), y2 = load4(b.y[2] + j);
        const v4d c0 = load4(b.c[0] + j), c1 = load4(b.c[1] + j), c2 = load4(b.c[2] + j);
        const v4d wd = wd_scale * load4(b.e + j);
        const v4d jv[6] = {y1 * c2 - y2 * c1, y2 * c0 - y0 * c2, y0 * c1 - y1 * c0, c0, c1, c2};
        int n = 0;
        for (int p = 0; p < 6; ++p) {
          const v4d wj = wd * jv[p];
          for (int q = p; q < 6; ++q) r[n++] -= wj * jv[q];
        }
      }
    }
    int n = 0;
    for (int p = 0; p < 6; ++p)
      for (int q = p; q < 6; ++q, ++n) acc.H(p, q) += (r[n][0] + r[n][1]) + (r[n][2] + r[n][3]);
    fold_touched(t, acc);
  }
};

}  // namespace

RegistrationResult align_ndt_stage(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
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
