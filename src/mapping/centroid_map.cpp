// The output map (CentroidVoxelMap): a two-level sparse grid. Voxels of edge voxel_m are grouped in
// bricks of 8^3; a hash (SlotTable) finds a brick, an occupancy bitmap (512 bits) + popcount rank
// finds a voxel's record in the brick's exactly-sized array, ordered by local index. No key and no
// hash slack per voxel: ~33 bytes per voxel while a brick is hot, 16 when it is cold (below).
//
// A batch (one sweep) is bucketed by brick first (stable counting sort), so each brick's records stay
// in cache while its points are added and new voxels are merged into a brick once per batch. The
// points of a voxel are accumulated in their batch order, so the sums are those of a plain per-voxel
// accumulation in point order (bit-identical to the 40-byte-record hash this replaced).
//
// Cold bricks: a brick not touched by the last cold_after_adds batches is compacted to 16 bytes per
// voxel (int16 mean offsets from the voxel centre: voxel/65534 steps, 0.31 um at 2 cm; mean time in
// microseconds from the brick's earliest mean, uint32; count, first sweep - brick base and the mean
// intensity in 1/65535 of the brick's largest mean, uint16 each) and expanded again when a point
// lands in it. A brick whose values do not fit (a count > 65535, times > 71 min or sweeps > 65535
// apart, a negative or non-finite intensity) stays hot: the compaction never loses more than that
// rounding. The walker leaves most of a long walk's map behind, so that map costs 16 bytes a voxel.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <malloc.h>
#include <deque>
#include <memory>

#include "voxel_hash.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace wearmap {
namespace {

using detail::KeyPacker;

struct Rec {  // a hot voxel: sums, accumulated as the 40-byte records before (same float order)
  float offset_sum[3];
  float intensity_sum;
  double time_sum;
  uint32_t count;
  uint32_t sweep;  // first sweep that reached the voxel
};
static_assert(sizeof(Rec) == 32);

constexpr size_t kColdBytes = 16;  // per voxel: 3 x int16 + uint32 + 3 x uint16 (struct of arrays)
constexpr double kOffsetSteps = 65534.0;  // int16 steps per voxel edge (|mean offset| <= voxel/2)

struct Brick {
  uint64_t key = 0;            // brick coordinates, 18 bits each
  uint64_t occ[8] = {};        // occupancy of the 512 voxels, local index x | y << 3 | z << 6
  uint32_t n = 0, cap = 0;     // voxels, hot records allocated
  uint32_t last_add = 0;       // batch counter when last touched
  uint32_t batch_stamp = 0, batch_id = 0;
  bool cold = false, keep_hot = false;
  std::unique_ptr<Rec[]> hot;         // hot form: records in arrival order ...
  std::unique_ptr<uint16_t[]> slot;   // ... and the record of each local index (512)
  uint8_t* packed = nullptr;          // cold form in the ColdLog, n * kColdBytes, by local index
  double t_base = 0.0;
  uint32_t sweep_base = 0;
  float intensity_step = 0.0f;

  bool has(uint32_t li) const { return (occ[li >> 6] >> (li & 63)) & 1; }
};

struct ColdView {  // the arrays of a packed brick
  int16_t* off;
  uint32_t* t_us;
  uint16_t *count, *dsweep, *intensity;
  ColdView(uint8_t* p, uint32_t n)
      : off(reinterpret_cast<int16_t*>(p)), t_us(reinterpret_cast<uint32_t*>(p + 6 * size_t{n})),
        count(reinterpret_cast<uint16_t*>(p + 10 * size_t{n})), dsweep(count + n), intensity(dsweep + n) {}
};

// uint32 array at byte 6n: unaligned when n is odd, so every access goes through memcpy.
uint32_t load_u32(const uint32_t* p) { uint32_t v; std::memcpy(&v, p, 4); return v; }
void store_u32(uint32_t* p, uint32_t v) { std::memcpy(p, &v, 4); }

// std::floor as an integer without the libm call (a PLT call without SSE4.1, three per point):
// exact for |x| < 2^62, where the truncation is exact; beyond, std::floor.
inline int64_t floor_i64(double x) {
  if (!(std::abs(x) < 4e18)) return static_cast<int64_t>(std::floor(x));
  const int64_t t = static_cast<int64_t>(x);
  return t - (static_cast<double>(t) > x);
}

constexpr uint64_t brick_key(uint64_t voxel_key) {  // 21-bit voxel coordinates -> 18-bit brick
  return ((voxel_key & 0x1FFFFF) >> 3) | (((voxel_key >> 21) & 0x1FFFFF) >> 3) << 18 |
         (((voxel_key >> 42) & 0x1FFFFF) >> 3) << 36;
}
constexpr uint32_t local_index(uint64_t k) {
  return static_cast<uint32_t>((k & 7) | ((k >> 21) & 7) << 3 | ((k >> 42) & 7) << 6);
}
constexpr uint64_t voxel_key(uint64_t bk, uint32_t li) {
  const uint64_t x = (bk & 0x3FFFF) << 3 | (li & 7), y = ((bk >> 18) & 0x3FFFF) << 3 | ((li >> 3) & 7),
                 z = ((bk >> 36) & 0x3FFFF) << 3 | (li >> 6);
  return x | y << 21 | z << 42;
}

// Where the cold bricks live: appended to 8 MB blocks (mmap'ed: freed blocks go back to the
// kernel). A brick expanded again leaves garbage behind; when the garbage reaches half of what is
// live, the live arrays slide down in place (in allocation order: a copy never overtakes its
// source) and the emptied blocks are freed. A heap block per brick instead fragmented glibc's arena:
// 538 MiB resident for 218 MB of map at 650 s.
class ColdLog {
 public:
  static constexpr size_t kBlock = size_t{8} << 20;
  uint8_t* alloc(size_t bytes, uint32_t brick) {
    if (blocks_.empty() || used_ + bytes > kBlock) {
      blocks_.emplace_back(kBlock);
      used_ = 0;
    }
    uint8_t* p = static_cast<uint8_t*>(blocks_.back().data()) + used_;
    used_ += bytes;
    live_ += bytes;
    entries_.push_back({p, brick, static_cast<uint32_t>(bytes)});
    return p;
  }
  void release(size_t bytes) { live_ -= bytes, garbage_ += bytes; }
  bool wants_compaction() const { return garbage_ > (size_t{1} << 20) && 2 * garbage_ > live_; }
  size_t memory_bytes() const { return blocks_.size() * kBlock + entries_.capacity() * sizeof(Entry); }
  // is_live(brick, p): the brick is cold with its array at p; moved(brick, q): it is now at q.
  template <class IsLive, class Moved>
  void compact(const IsLive& is_live, const Moved& moved) {
    size_t block = 0, used = 0, w = 0;
    for (const Entry& e : entries_) {
      if (!is_live(e.brick, e.p)) continue;
      if (used + e.bytes > kBlock) ++block, used = 0;
      uint8_t* q = static_cast<uint8_t*>(blocks_[block].data()) + used;
      if (q != e.p) std::memmove(q, e.p, e.bytes), moved(e.brick, q);
      used += e.bytes;
      entries_[w++] = {q, e.brick, e.bytes};
    }
    entries_.resize(w);
    blocks_.resize(entries_.empty() ? 0 : block + 1);
    used_ = used;
    garbage_ = 0;
  }

 private:
  struct Entry {
    uint8_t* p;
    uint32_t brick, bytes;
  };
  std::vector<detail::ZeroedBuffer> blocks_;
  std::vector<Entry> entries_;  // allocation order
  size_t used_ = 0, live_ = 0, garbage_ = 0;
};

}  // namespace

struct CentroidVoxelMap::Impl {
  KeyPacker packer;
  uint32_t cold_after = 64;
  detail::SlotTable index;  // brick key -> brick
  std::deque<Brick> bricks;  // creation order (the output order)
  std::vector<uint32_t> hot_list;  // bricks that are hot, checked for compaction
  ColdLog log;
  size_t count = 0, packed_bytes = 0, hot_bytes = 0;
  uint32_t adds = 0;
  bool has_intensity = false;
  // per batch
  std::vector<uint64_t> keys;
  std::vector<uint32_t> batch_of, order, starts, touched;

  void expand(Brick& b);
  void grow(Brick& b);
  void compact(uint32_t id);
  void compact_stale();
  void compact_log();
  void merge_points(uint32_t id, const uint32_t* idx, size_t m, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<float>& intensity, const std::vector<double>& time_s, uint32_t sweep);
  template <class F>
  void for_each_voxel(const Brick& b, F&& f) const;  // f(voxel key, centroid offset, mean time, intensity, sweep)
};

void CentroidVoxelMap::Impl::expand(Brick& b) {
  const ColdView v(b.packed, b.n);
  b.cap = b.n + b.n / 4 + 4;  // it is being re-observed: room for new voxels
  std::unique_ptr<Rec[]> hot(new Rec[b.cap]);
  b.slot.reset(new uint16_t[512]);
  uint32_t j = 0;
  for (int w = 0; w < 8; ++w)
    for (uint64_t bits = b.occ[w]; bits; bits &= bits - 1) b.slot[w * 64 + std::countr_zero(bits)] = static_cast<uint16_t>(j++);
  const double step = 1.0 / (packer.inv * kOffsetSteps);
  for (uint32_t j = 0; j < b.n; ++j) {
    Rec& r = hot[j];
    r.count = v.count[j];
    const double c = r.count;
    for (int a = 0; a < 3; ++a) r.offset_sum[a] = static_cast<float>(v.off[3 * j + a] * step * c);
    r.time_sum = (b.t_base + load_u32(v.t_us + j) * 1e-6) * c;
    r.intensity_sum = static_cast<float>(v.intensity[j] * double(b.intensity_step) * c);
    r.sweep = b.sweep_base + v.dsweep[j];
  }
  b.hot = std::move(hot);
  log.release(kColdBytes * b.n);
  b.packed = nullptr;
  b.cold = false;
  packed_bytes -= kColdBytes * b.n;
  hot_bytes += sizeof(Rec) * b.cap + 1024;
}

void CentroidVoxelMap::Impl::compact(uint32_t id) {
  Brick& b = bricks[id];
  double t_min = INFINITY, t_max = -INFINITY;
  float i_max = 0.0f;
  uint32_t s_min = UINT32_MAX, s_max = 0;
  for (uint32_t j = 0; j < b.n; ++j) {  // (any order)
    const Rec& r = b.hot[j];
    const double t = r.time_sum / r.count;
    const float in = r.intensity_sum / r.count;
    if (r.count > 65535 || !std::isfinite(t) || !(in >= 0.0f) || !std::isfinite(in)) return void(b.keep_hot = true);
    t_min = std::min(t_min, t), t_max = std::max(t_max, t), i_max = std::max(i_max, in);
    s_min = std::min(s_min, r.sweep), s_max = std::max(s_max, r.sweep);
  }
  if ((t_max - t_min) * 1e6 > 4.0e9 || s_max - s_min > 65535) return void(b.keep_hot = true);
  b.t_base = t_min;
  b.sweep_base = s_min;
  b.intensity_step = i_max > 0.0f ? i_max / 65535.0f : 0.0f;
  uint8_t* packed = log.alloc(kColdBytes * b.n, id);
  const ColdView v(packed, b.n);
  const double per_step = packer.inv * kOffsetSteps;
  uint32_t j = 0;
  for (int w = 0; w < 8; ++w)
    for (uint64_t bits = b.occ[w]; bits; bits &= bits - 1, ++j) {
    const Rec& r = b.hot[b.slot[w * 64 + std::countr_zero(bits)]];
    const double inv = 1.0 / r.count;
    for (int a = 0; a < 3; ++a)
      v.off[3 * j + a] = static_cast<int16_t>(std::clamp(std::lround(r.offset_sum[a] * inv * per_step), -32767L, 32767L));
    store_u32(v.t_us + j, static_cast<uint32_t>(std::lround((r.time_sum * inv - b.t_base) * 1e6)));
    v.count[j] = static_cast<uint16_t>(r.count);
    v.dsweep[j] = static_cast<uint16_t>(r.sweep - s_min);
    v.intensity[j] = b.intensity_step > 0.0f
                         ? static_cast<uint16_t>(std::min(65535L, std::lround(r.intensity_sum * inv / b.intensity_step)))
                         : 0;
  }
  b.packed = packed;
  b.hot.reset();
  b.slot.reset();
  b.cold = true;
  packed_bytes += kColdBytes * b.n;
  hot_bytes -= sizeof(Rec) * b.cap + 1024;
  b.cap = 0;
}

void CentroidVoxelMap::Impl::compact_stale() {
  size_t w = 0;
  for (uint32_t id : hot_list) {
    Brick& b = bricks[id];
    if (!b.keep_hot && adds - b.last_add >= cold_after) compact(id);
    if (!b.cold && !b.keep_hot) hot_list[w++] = id;
  }
  hot_list.resize(w);
}

void CentroidVoxelMap::Impl::compact_log() {
  log.compact([this](uint32_t id, const uint8_t* p) { return bricks[id].cold && bricks[id].packed == p; },
              [this](uint32_t id, uint8_t* q) { bricks[id].packed = q; });
}

void CentroidVoxelMap::Impl::merge_points(uint32_t id, const uint32_t* idx, size_t m,
                                          const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<float>& intensity, const std::vector<double>& time_s,
                                          uint32_t sweep) {
  Brick& b = bricks[id];
  if (b.cold) {
    expand(b);
    hot_list.push_back(id);
  }
  const Eigen::Vector3d origin = *packer.origin;
  const double voxel = 1.0 / packer.inv;
  for (size_t j = 0; j < m; ++j) {
    const uint32_t i = idx[j];
    const uint64_t k = keys[i];
    const uint32_t li = local_index(k);
    Rec* r;
    if (b.has(li)) {
      r = &b.hot[b.slot[li]];
    } else {
      if (b.n == b.cap) grow(b);
      b.occ[li >> 6] |= uint64_t{1} << (li & 63);
      b.slot[li] = static_cast<uint16_t>(b.n);
      r = &b.hot[b.n++];
      *r = Rec{{0.0f, 0.0f, 0.0f}, 0.0f, 0.0, 0, sweep};
      ++count;
    }
    // point - voxel centre, from the integer voxel coordinates of the key
    const Eigen::Vector3d off = (points[i] - origin) - (KeyPacker::unpack(k).array() + 0.5).matrix() * voxel;
    r->offset_sum[0] += static_cast<float>(off.x());
    r->offset_sum[1] += static_cast<float>(off.y());
    r->offset_sum[2] += static_cast<float>(off.z());
    r->time_sum += time_s[i];
    if (!intensity.empty()) r->intensity_sum += intensity[i];
    ++r->count;
  }
}

void CentroidVoxelMap::Impl::grow(Brick& b) {
  const uint32_t cap = b.cap == 0 ? 16 : std::min<uint32_t>(512, b.cap + b.cap / 2);
  std::unique_ptr<Rec[]> hot(new Rec[cap]);
  if (b.n) std::memcpy(hot.get(), b.hot.get(), sizeof(Rec) * b.n);
  if (!b.slot) b.slot.reset(new uint16_t[512]), hot_bytes += 1024;
  hot_bytes += sizeof(Rec) * (cap - b.cap);
  b.hot = std::move(hot);
  b.cap = cap;
}

CentroidVoxelMap::CentroidVoxelMap(double voxel_m, unsigned cold_after_adds) : impl_(std::make_unique<Impl>()) {
  impl_->packer.inv = 1.0 / voxel_m;
  impl_->cold_after = std::max(1u, cold_after_adds);
}
CentroidVoxelMap::~CentroidVoxelMap() = default;
CentroidVoxelMap::CentroidVoxelMap(CentroidVoxelMap&&) noexcept = default;
CentroidVoxelMap& CentroidVoxelMap::operator=(CentroidVoxelMap&&) noexcept = default;

void CentroidVoxelMap::add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
                           const std::vector<double>& time_s, uint32_t sweep) {
  Impl& m = *impl_;
  const size_t n = points.size();
  if (n == 0) return;
  if (!intensity.empty()) m.has_intensity = true;
  if (!m.packer.origin) m.packer.origin = points[0];
  const Eigen::Vector3d origin = *m.packer.origin;
  const double inv = m.packer.inv;
  const uint32_t stamp = ++m.adds;
  const auto key_of = [&m](uint32_t slot) { return m.bricks[slot].key; };
  // 1. voxel key and brick of every point (consecutive points of a scan line share a brick)
  m.keys.resize(n);
  m.batch_of.resize(n);
  m.touched.clear();
  uint64_t last_bk = ~0ULL;
  uint32_t last_batch = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (points[i] - origin) * inv;
    const uint64_t k = KeyPacker::pack(floor_i64(q.x()), floor_i64(q.y()), floor_i64(q.z()));
    m.keys[i] = k;
    const uint64_t bk = brick_key(k);
    if (bk != last_bk) {
      bool inserted = false;
      const uint32_t id = m.index.find_or_insert(bk, static_cast<uint32_t>(m.bricks.size()), key_of, &inserted);
      if (inserted) {
        m.bricks.emplace_back().key = bk;
        m.hot_list.push_back(id);
      }
      Brick& b = m.bricks[id];
      if (b.batch_stamp != stamp) {
        b.batch_stamp = stamp;
        b.batch_id = static_cast<uint32_t>(m.touched.size());
        m.touched.push_back(id);
      }
      last_bk = bk;
      last_batch = b.batch_id;
    }
    m.batch_of[i] = last_batch;
  }
  // 2. stable counting sort of the points by brick (first-touch order)
  const size_t nb = m.touched.size();
  m.starts.assign(nb + 1, 0);
  for (size_t i = 0; i < n; ++i) ++m.starts[m.batch_of[i] + 1];
  for (size_t j = 0; j < nb; ++j) m.starts[j + 1] += m.starts[j];
  m.order.resize(n);
  {
    std::vector<uint32_t>& pos = m.batch_of;  // reused in place: batch id -> write position
    std::vector<uint32_t> next(m.starts.begin(), m.starts.end() - 1);
    for (size_t i = 0; i < n; ++i) m.order[next[pos[i]]++] = static_cast<uint32_t>(i);
  }
  // 3. each brick's points, then its new voxels merged in
  for (size_t j = 0; j < nb; ++j) {
    // Most bricks get a few points per sweep: their header, slot index and records are the misses,
    // so the next bricks' are fetched ahead (the header two bricks ahead, its arrays one ahead).
    if (j + 2 < nb) __builtin_prefetch(&m.bricks[m.touched[j + 2]]);
    if (j + 1 < nb) {
      const Brick& nx = m.bricks[m.touched[j + 1]];
      if (nx.slot) __builtin_prefetch(nx.slot.get() + local_index(m.keys[m.order[m.starts[j + 1]]]));
      if (nx.hot) __builtin_prefetch(nx.hot.get()), __builtin_prefetch(nx.hot.get() + 2);
      if (nx.packed) __builtin_prefetch(nx.packed);
    }
    m.merge_points(m.touched[j], m.order.data() + m.starts[j], m.starts[j + 1] - m.starts[j], points, intensity,
                   time_s, sweep);
    m.bricks[m.touched[j]].last_add = stamp;
  }
  if (stamp % 8 == 0) {
    m.compact_stale();
    if (m.log.wants_compaction()) m.compact_log();
  }
  // Bricks change form all the time (hot arrays grow, cold ones replace them and back): glibc keeps
  // the freed blocks in its arena, where the pages of a long walk's map add up to ~2x what is live
  // (measured: 516 MiB resident for 188 MB of map at 650 s). Hand the free pages back now and then.
  if (stamp % 256 == 0) malloc_trim(0);
}

template <class F>
void CentroidVoxelMap::Impl::for_each_voxel(const Brick& b, F&& f) const {
  const double step = 1.0 / (packer.inv * kOffsetSteps);
  const ColdView v(b.packed, b.n);
  uint32_t j = 0;
  for (int w = 0; w < 8; ++w)
    for (uint64_t bits = b.occ[w]; bits; bits &= bits - 1, ++j) {
      const uint64_t k = voxel_key(b.key, static_cast<uint32_t>(w * 64 + std::countr_zero(bits)));
      if (!b.cold) {
        const Rec& r = b.hot[b.slot[w * 64 + std::countr_zero(bits)]];
        const double inv = 1.0 / r.count;
        f(packer.centre(k) + Eigen::Vector3d(r.offset_sum[0], r.offset_sum[1], r.offset_sum[2]) * inv,
          r.time_sum * inv, static_cast<float>(r.intensity_sum * inv), r.sweep);
      } else {
        f(packer.centre(k) + Eigen::Vector3d(v.off[3 * j], v.off[3 * j + 1], v.off[3 * j + 2]) * step,
          b.t_base + load_u32(v.t_us + j) * 1e-6, static_cast<float>(v.intensity[j] * double(b.intensity_step)),
          b.sweep_base + v.dsweep[j]);
      }
    }
}

size_t CentroidVoxelMap::size() const { return impl_->count; }

size_t CentroidVoxelMap::memory_bytes() const {
  const Impl& m = *impl_;
  return m.hot_bytes + m.log.memory_bytes() + m.bricks.size() * sizeof(Brick) + m.index.memory_bytes();
}

size_t CentroidVoxelMap::cold_voxels() const { return impl_->packed_bytes / kColdBytes; }

namespace {
struct CloudFiller {
  PointCloud& out;
  bool intensity;
  void operator()(const Eigen::Vector3d& p, double t, float in, uint32_t sweep) {
    out.xyz.push_back(p);
    out.time.push_back(t);
    out.sweep.push_back(sweep);
    if (intensity) out.intensity.push_back(in);
  }
};
void reserve_cloud(PointCloud& c, size_t n, bool intensity) {
  c.xyz.reserve(n);
  c.time.reserve(n);
  c.sweep.reserve(n);
  if (intensity) c.intensity.reserve(n);
}
}  // namespace

void CentroidVoxelMap::for_each_chunk(size_t max_points, const std::function<void(const PointCloud&)>& f) const {
  const Impl& m = *impl_;
  max_points = std::max<size_t>(max_points, 512);
  PointCloud chunk;
  reserve_cloud(chunk, max_points, m.has_intensity);
  CloudFiller fill{chunk, m.has_intensity};
  for (const Brick& b : m.bricks) {
    if (chunk.size() + b.n > max_points) {
      f(chunk);
      chunk.xyz.clear(), chunk.time.clear(), chunk.sweep.clear(), chunk.intensity.clear();  // capacity kept
    }
    m.for_each_voxel(b, fill);
  }
  if (!chunk.empty()) f(chunk);
}

PointCloud CentroidVoxelMap::cloud() const {
  PointCloud out;
  reserve_cloud(out, impl_->count, impl_->has_intensity);
  CloudFiller fill{out, impl_->has_intensity};
  for (const Brick& b : impl_->bricks) impl_->for_each_voxel(b, fill);
  return out;
}

PointCloud CentroidVoxelMap::take_cloud() {
  Impl& m = *impl_;
  PointCloud out;
  // Reserved, not resized: the cloud's pages are committed as it is filled while the converted
  // bricks are freed, so the map and the cloud are never both whole.
  reserve_cloud(out, m.count, m.has_intensity);
  CloudFiller fill{out, m.has_intensity};
  m.index = detail::SlotTable();
  m.keys = {};
  // The hot arrays are small heap blocks, handed back to the kernel every 32 MB (glibc keeps freed
  // blocks in its arena otherwise); the cold log is freed at the end.
  size_t freed = 0;
  for (Brick& b : m.bricks) {
    m.for_each_voxel(b, fill);
    if (!b.cold) freed += sizeof(Rec) * b.cap + 1024;
    b.hot.reset();
    b.slot.reset();
    if (freed > (size_t{32} << 20)) malloc_trim(0), freed = 0;
  }
  m.bricks.clear();
  m.log = ColdLog();
  malloc_trim(0);
  const double inv_voxel = m.packer.inv;
  const uint32_t cold_after = m.cold_after;
  impl_ = std::make_unique<Impl>();
  impl_->packer.inv = inv_voxel;
  impl_->cold_after = cold_after;
  return out;
}

}  // namespace wearmap
