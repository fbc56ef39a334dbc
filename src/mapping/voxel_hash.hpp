#pragma once
// Internal to the mapping part: voxel keys and an open-addressing hash from a packed voxel key to a
// dense slot (the index of the voxel's record, in insertion order).
//
// Why not std::unordered_map: a node per voxel (~60 bytes with the bucket array) and two dependent
// cache misses per lookup. Here a table entry is 8 bytes (32-bit fingerprint of the key's hash +
// 32-bit slot), linear probing, load <= 1/2; the caller keeps the full key in its slot record and
// confirms a fingerprint match there (the record is touched anyway to accumulate the point).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace wearmap::detail {

// Voxel indices relative to an origin fixed at the first point (UTM-sized coordinates stay small),
// packed 21 bits per axis: +-1M voxels, i.e. +-20 km at 2 cm.
struct KeyPacker {
  std::optional<Eigen::Vector3d> origin;
  double inv = 1.0;
  static uint64_t pack(int64_t x, int64_t y, int64_t z) {
    const uint64_t ux = static_cast<uint64_t>(x + (1 << 20)) & 0x1FFFFF;
    const uint64_t uy = static_cast<uint64_t>(y + (1 << 20)) & 0x1FFFFF;
    const uint64_t uz = static_cast<uint64_t>(z + (1 << 20)) & 0x1FFFFF;
    return ux | (uy << 21) | (uz << 42);
  }
  static Eigen::Vector3d unpack(uint64_t k) {  // integer voxel coordinates as doubles
    return Eigen::Vector3d(static_cast<double>(static_cast<int64_t>(k & 0x1FFFFF) - (1 << 20)),
                           static_cast<double>(static_cast<int64_t>((k >> 21) & 0x1FFFFF) - (1 << 20)),
                           static_cast<double>(static_cast<int64_t>((k >> 42) & 0x1FFFFF) - (1 << 20)));
  }
  uint64_t key(const Eigen::Vector3d& p) {
    if (!origin) origin = p;
    const Eigen::Vector3d q = (p - *origin) * inv;
    return pack(static_cast<int64_t>(std::floor(q.x())), static_cast<int64_t>(std::floor(q.y())),
                static_cast<int64_t>(std::floor(q.z())));
  }
  // Centre of the voxel of key k (requires origin).
  Eigen::Vector3d centre(uint64_t k) const { return *origin + (unpack(k).array() + 0.5).matrix() / inv; }
};

inline uint64_t mix64(uint64_t k) {  // splitmix64 finalizer: voxel keys are highly regular
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

class SlotTable {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  // The slot of key, or kNone. key_of(slot) returns the full key stored by the caller.
  template <class KeyOf>
  uint32_t find(uint64_t key, const KeyOf& key_of) const {
    if (entries_.empty()) return kNone;
    const uint64_t h = mix64(key);
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) return kNone;
      if (static_cast<uint32_t>(e >> 32) == fp && key_of(static_cast<uint32_t>(e)) == key) return static_cast<uint32_t>(e);
    }
  }

  // The slot of key; when absent, inserts it as new_slot (and sets *inserted).
  template <class KeyOf>
  uint32_t find_or_insert(uint64_t key, uint32_t new_slot, const KeyOf& key_of, bool* inserted) {
    if (2 * (size_ + 1) > entries_.size()) grow(key_of, size_ + 1);
    return find_or_insert_hashed(key, mix64(key), new_slot, key_of, inserted);
  }

  // The same with h = mix64(key) computed by the caller; requires reserve() for the insertion.
  template <class KeyOf>
  uint32_t find_or_insert_hashed(uint64_t key, uint64_t h, uint32_t new_slot, const KeyOf& key_of, bool* inserted) {
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) {
        entries_[i] = (static_cast<uint64_t>(fp) << 32) | new_slot;
        ++size_;
        *inserted = true;
        return new_slot;
      }
      if (static_cast<uint32_t>(e >> 32) == fp && key_of(static_cast<uint32_t>(e)) == key) {
        *inserted = false;
        return static_cast<uint32_t>(e);
      }
    }
  }

  // Room for n keys in total without growing.
  template <class KeyOf>
  void reserve(size_t n, const KeyOf& key_of) {
    if (2 * n > entries_.size()) grow(key_of, n);
  }

  // Software prefetch of the first probe of hash h (batched inserts hide the memory latency: the
  // table is tens of MB, one random DRAM access per point otherwise).
  void prefetch(uint64_t h) const {
    if (!entries_.empty()) __builtin_prefetch(&entries_[h & mask_]);
  }
  // The slot in the first probe position of h when its fingerprint matches (a likely hit), else kNone.
  uint32_t peek(uint64_t h) const {
    if (entries_.empty()) return kNone;
    const uint64_t e = entries_[h & mask_];
    return e != kEmpty && static_cast<uint32_t>(e >> 32) == static_cast<uint32_t>(h >> 32) ? static_cast<uint32_t>(e)
                                                                                           : kNone;
  }

  size_t size() const { return size_; }
  size_t memory_bytes() const { return entries_.capacity() * sizeof(uint64_t); }
  void clear() {
    entries_.clear();
    entries_.shrink_to_fit();
    size_ = 0;
    mask_ = 0;
  }

 private:
  static constexpr uint64_t kEmpty = ~0ULL;  // slot kNone never stored

  template <class KeyOf>
  void grow(const KeyOf& key_of, size_t n) {
    std::vector<uint64_t> old;
    old.swap(entries_);
    size_t cap = old.empty() ? 1024 : old.size() * 2;
    while (2 * n > cap) cap *= 2;
    entries_.assign(cap, kEmpty);
    mask_ = cap - 1;
    for (uint64_t e : old) {
      if (e == kEmpty) continue;
      const uint64_t h = mix64(key_of(static_cast<uint32_t>(e)));
      size_t i = h & mask_;
      while (entries_[i] != kEmpty) i = (i + 1) & mask_;
      entries_[i] = e;
    }
  }

  std::vector<uint64_t> entries_;
  size_t size_ = 0, mask_ = 0;
};

}  // namespace wearmap::detail
