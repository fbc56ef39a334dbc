#include "wearmap/mapping/voxel_map.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "centroid_map_impl.hpp"

namespace wearmap {

CentroidVoxelMap::CentroidVoxelMap(double voxel_m) : impl_(std::make_unique<Impl>(voxel_m)) {}
CentroidVoxelMap::~CentroidVoxelMap() = default;
CentroidVoxelMap::CentroidVoxelMap(CentroidVoxelMap&&) noexcept = default;
CentroidVoxelMap& CentroidVoxelMap::operator=(CentroidVoxelMap&&) noexcept = default;

void CentroidVoxelMap::Batcher::prepare(const std::vector<Eigen::Vector3d>& points, Batch& out) {
  const size_t n = points.size();
  out.hashes.resize(n);
  out.offsets.resize(3 * n);
  if (n == 0) return;
  if (!has_origin_) origin_ = points[0], has_origin_ = true;
  out.origin = origin_;
  const Eigen::Vector3d origin = origin_;
  const double inv = inv_, voxel = 1.0 / inv;
  // Per point, in one sequential pass: the hash of its voxel key and its offset from the voxel
  // centre (as float, the type it is summed in), so the memory-bound loop of add() does little else.
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (points[i] - origin) * inv;
    const uint64_t k = KeyPacker::pack(floor_i64(q.x()), floor_i64(q.y()), floor_i64(q.z()));
    out.hashes[i] = detail::mix64(k);
    // point - voxel centre, from the integer voxel coordinates of the key
    const Eigen::Vector3d off = (points[i] - origin) - (KeyPacker::unpack(k).array() + 0.5).matrix() * voxel;
    out.offsets[3 * i] = static_cast<float>(off.x());
    out.offsets[3 * i + 1] = static_cast<float>(off.y());
    out.offsets[3 * i + 2] = static_cast<float>(off.z());
  }
}

void CentroidVoxelMap::add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
                           const std::vector<double>& time_s, uint32_t sweep) {
  Impl& m = *impl_;
  if (points.empty()) return;
  m.batcher.prepare(points, m.batch);  // the hashes and offsets; the attributes are read in place
  m.merge(m.batch, intensity, time_s, sweep);
}

void CentroidVoxelMap::add(const Batch& batch) { impl_->merge(batch, batch.intensity, batch.time_s, batch.sweep); }

void CentroidVoxelMap::Impl::merge(const Batch& batch, const std::vector<float>& intensity,
                                   const std::vector<double>& time_s, uint32_t sweep) {
  Impl& m = *this;
  const size_t n = batch.size();
  if (n == 0) return;
  if (batch.offsets.size() != 3 * n || time_s.size() != n || (!intensity.empty() && intensity.size() != n))
    throw std::invalid_argument("CentroidVoxelMap::add: batch sizes differ");
  if (!m.packer.origin) m.packer.origin = batch.origin;
  else if (*m.packer.origin != batch.origin)
    throw std::invalid_argument("CentroidVoxelMap::add: a batch from another Batcher (key origin differs)");
  if (!intensity.empty()) m.has_intensity = true;
  if (m.spill && m.spill->due(m.count, m.chunks.size() * kChunkBytes + m.index.memory_bytes())) m.spill_all();
  m.index.reserve(m.index.size() + n);
  if (m.sweep_starts.empty() || m.sweep_starts.back().second != sweep)
    m.sweep_starts.emplace_back(static_cast<uint32_t>(m.count), sweep);
  // The table confirms a fingerprint match (top 32 bits of the hash) with the record's low 32 bits.
  const auto hash_lo_of = [&m](uint32_t slot) { return uint64_t{m.acc(slot).hash_lo}; };
  // Software pipeline over the points: the table entry of point i + kAhead is prefetched; the entry
  // of point i + kPeek (cached by now) is peeked at for the slot of the point's voxel, whose record is
  // prefetched; point i then needs no table probe when its record confirms that slot (most points:
  // an existing voxel at or near its home), else it probes (a new voxel, or a voxel inserted by one of
  // the points just before). (Skipping the probe of a point whose voxel an earlier point of the batch
  // just had, through a small cache of recent keys, was tried in session 5: 23% fewer probes, not
  // faster: those lines were in cache. The points sorted by hash, one probe per distinct voxel in table
  // order: 1.4x slower in bench_map, session 7: the per-point data read out of order.)
  constexpr size_t kAhead = 16, kPeek = kAhead / 2;
  constexpr uint32_t kNone = detail::MapTable::kNone;
  uint32_t candidate[kAhead];
  std::fill(std::begin(candidate), std::end(candidate), kNone);
  for (size_t i = 0; i < std::min(n, kAhead); ++i) m.index.prefetch(batch.hashes[i]);
  const bool with_intensity = !intensity.empty();
  // Plain pointers: the accumulating stores below cannot then be taken to change the vectors.
  const uint64_t* hashes = batch.hashes.data();
  const float* offsets = batch.offsets.data();
  const double* times = time_s.data();
  const float* intensities = intensity.data();
  for (size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) m.index.prefetch(hashes[i + kAhead]);
    if (i + kPeek < n) {
      const uint32_t s = m.index.peek(hashes[i + kPeek]);
      candidate[(i + kPeek) % kAhead] = s;
      if (s < m.count) m.prefetch_record(s);  // (kNone is not)
    }
    const uint64_t h = hashes[i];
    const uint32_t lo = static_cast<uint32_t>(h);
    uint32_t slot = candidate[i % kAhead];
    if (slot == kNone || m.acc(slot).hash_lo != lo) {
      bool inserted = false;
      slot = m.index.find_or_insert(lo, h, static_cast<uint32_t>(m.count), hash_lo_of, &inserted);
      if (inserted) m.append(h);
    }
    Acc& a = m.acc(slot);
    a.offset_sum[0] += offsets[3 * i];
    a.offset_sum[1] += offsets[3 * i + 1];
    a.offset_sum[2] += offsets[3 * i + 2];
    a.time_sum += times[i];
    if (with_intensity) a.intensity_sum += intensities[i];
    ++a.count;
  }
}

size_t CentroidVoxelMap::size() const { return impl_->count; }

size_t CentroidVoxelMap::memory_bytes() const {
  return impl_->chunks.size() * kChunkBytes + impl_->index.memory_bytes();
}

namespace {
// The centroids of one chunk's n records into xyz (the key from the hash: the chunk's hash top |
// hash_lo), moved by T when given (transform_in_place's arithmetic: R p + t).
void chunk_positions(const KeyPacker& packer, const Acc* accs, const uint32_t* hash_tops, size_t n,
                     const Eigen::Isometry3d* T, Eigen::Vector3d* xyz) {
  const Eigen::Matrix3d R = T ? Eigen::Matrix3d(T->linear()) : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d t = T ? Eigen::Vector3d(T->translation()) : Eigen::Vector3d::Zero();
  for (size_t j = 0; j < n; ++j) {
    const Acc& a = accs[j];
    const uint64_t key = detail::unmix64((uint64_t{hash_tops[j]} << 32) | a.hash_lo);
    const Eigen::Vector3d p =
        packer.centre(key) + Eigen::Vector3d(a.offset_sum[0], a.offset_sum[1], a.offset_sum[2]) * (1.0 / a.count);
    xyz[j] = T ? Eigen::Vector3d(R * p + t) : p;
  }
}

// The other fields of the records [first, first + n) of one chunk, appended to out: mean time,
// mean intensity, the first sweep from the add() ranges (sweep_starts, walked along chunk by chunk).
class AttributeFiller {
 public:
  AttributeFiller(const std::vector<std::pair<uint32_t, uint32_t>>& sweep_starts, bool intensity)
      : sweeps_(sweep_starts), intensity_(intensity) {}
  void fill(const Acc* accs, size_t n, size_t first, PointCloud& out) {
    for (size_t j = 0; j < n; ++j) {
      const Acc& a = accs[j];
      const double inv = 1.0 / a.count;
      out.time.push_back(a.time_sum * inv);
      out.sweep.push_back(sweeps_.of(first + j));
      if (intensity_) out.intensity.push_back(static_cast<float>(a.intensity_sum * inv));
    }
  }

 private:
  SweepOfSlot sweeps_;
  bool intensity_;
};

// The cloud's positions sized (Eigen's default constructor writes nothing), its other fields
// reserved: each page is first touched as the cloud is filled.
PointCloud cloud_for(size_t n, bool intensity) {
  PointCloud out;
  out.xyz.resize(n);
  out.time.reserve(n);
  out.sweep.reserve(n);
  if (intensity) out.intensity.reserve(n);
  return out;
}
}  // namespace

PointCloud CentroidVoxelMap::cloud() const {
  const Impl& m = *impl_;
  PointCloud out = cloud_for(m.count, m.has_intensity);
  AttributeFiller attributes(m.sweep_starts, m.has_intensity);
  for (size_t c = 0; c < m.used_chunks(); ++c) {
    const Acc* accs = static_cast<const Acc*>(m.chunks[c].data());
    const size_t n = std::min<size_t>(kChunk, m.count - c * kChunk);
    chunk_positions(m.packer, accs, Impl::hash_tops(m.chunks[c]), n, nullptr, out.xyz.data() + c * kChunk);
    attributes.fill(accs, n, c * kChunk, out);
  }
  return out;
}

PointCloud CentroidVoxelMap::take_cloud(int num_threads, const Eigen::Isometry3d* T_dst_map) {
  Impl& m = *impl_;
  m.index = detail::MapTable();
  m.batch = {};
  // The converted chunks are freed as the cloud is filled, so the map and the cloud are never both
  // whole (the peak is about the larger).
  PointCloud out = cloud_for(m.count, m.has_intensity);
  detail::advise_huge_pages(out.xyz.data(), out.xyz.capacity() * sizeof(Eigen::Vector3d));
  detail::advise_huge_pages(out.time.data(), out.time.capacity() * sizeof(double));
  detail::advise_huge_pages(out.sweep.data(), out.sweep.capacity() * sizeof(uint32_t));
  detail::advise_huge_pages(out.intensity.data(), out.intensity.capacity() * sizeof(float));
  const size_t n_chunks = m.used_chunks();
  m.chunks.resize(n_chunks);  // chunks kept after a spill and not refilled hold nothing
  const auto records = [&m](size_t c) { return std::min<size_t>(kChunk, m.count - c * kChunk); };
  const auto positions = [&](size_t c) {
    chunk_positions(m.packer, static_cast<const Acc*>(m.chunks[c].data()), Impl::hash_tops(m.chunks[c]), records(c),
                    T_dst_map, out.xyz.data() + c * kChunk);
  };
  AttributeFiller filler(m.sweep_starts, m.has_intensity);
  const auto attributes = [&](size_t c) {
    filler.fill(static_cast<const Acc*>(m.chunks[c].data()), records(c), c * kChunk, out);
  };
  if (num_threads < 2 || n_chunks < 2) {
    for (size_t c = 0; c < n_chunks; ++c) positions(c), attributes(c), m.chunks[c] = detail::ZeroedBuffer();
  } else {
    // Two threads, one the positions and one the attributes of each chunk, in step: neither starts
    // a chunk before the other has ended the one before, and this thread frees each chunk once both
    // have ended it, so no more of the map is alive (nor more of the cloud touched) than on one
    // thread (threads running apart: one 65 s peak of 341,484 KiB vs ~326,000). (The conversion
    // was ~0.1 s on one core after the 65 s walk's sweeps, with the other core idle.)
    std::atomic<size_t> positions_done{0}, attributes_done{0};
    const auto end_chunk = [](size_t c, std::atomic<size_t>& mine, const std::atomic<size_t>& other) {
      mine.store(c + 1);
      mine.notify_one();
      for (size_t o; (o = other.load()) < c + 1;) other.wait(o);
    };
    std::exception_ptr error;
    std::thread helper([&] {
      try {
        for (size_t c = 0; c < n_chunks; ++c) attributes(c), end_chunk(c, attributes_done, positions_done);
      } catch (...) {
        error = std::current_exception();
        attributes_done.store(n_chunks);  // the positions go on alone
        attributes_done.notify_one();
      }
    });
    for (size_t c = 0; c < n_chunks; ++c)
      positions(c), end_chunk(c, positions_done, attributes_done), m.chunks[c] = detail::ZeroedBuffer();
    helper.join();
    if (error) std::rethrow_exception(error);
  }
  impl_ = std::make_unique<Impl>(m.voxel_m);
  return out;
}

}  // namespace wearmap
