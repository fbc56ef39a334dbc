#pragma once
// Internal to the mapping part: an open-addressing set of 64-bit voxel keys (the evaluation map's
// "first point per voxel" test). The full key is the table entry (key + 1; 0 is empty, so zeroed
// memory is an empty table), so a lookup reads one array only: a SlotTable entry holds a
// fingerprint whose match must be confirmed in the caller's record array, a second cache miss per
// point in a table of millions of voxels. Linear probing, load <= 1/2.
#include <cstdint>

#include "voxel_hash.hpp"

namespace wearmap::detail {

class KeySet {
 public:
  size_t size() const { return size_; }
  size_t memory_bytes() const { return cap_ * sizeof(uint64_t); }
  void clear() { *this = KeySet(); }

  // Room for n keys in total without growing (insert_hashed() needs it).
  void reserve(size_t n) {
    if (2 * n > cap_) grow(n);
  }
  // Software prefetch of the first probe of hash h (batched inserts hide the memory latency).
  void prefetch(uint64_t h) const {
    if (cap_) __builtin_prefetch(&entries_[h & mask_]);
  }
  // Inserts key (h = mix64(key)); true when it was not in the set. Requires reserve().
  bool insert_hashed(uint64_t key, uint64_t h) {
    const uint64_t e = key + 1;
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      if (entries_[i] == e) return false;
      if (entries_[i] == 0) {
        entries_[i] = e;
        ++size_;
        return true;
      }
    }
  }

 private:
  void grow(size_t n) {
    size_t cap = cap_ == 0 ? 1024 : cap_ * 2;
    while (2 * n > cap) cap *= 2;
    ZeroedBuffer buf(cap * sizeof(uint64_t));
    uint64_t* fresh = static_cast<uint64_t*>(buf.data());
    const size_t mask = cap - 1;
    for (size_t j = 0; j < cap_; ++j) {
      const uint64_t e = entries_[j];
      if (e == 0) continue;
      size_t i = mix64(e - 1) & mask;
      while (fresh[i] != 0) i = (i + 1) & mask;
      fresh[i] = e;
    }
    buf_ = std::move(buf);
    entries_ = fresh;
    cap_ = cap;
    mask_ = mask;
  }

  ZeroedBuffer buf_;
  uint64_t* entries_ = nullptr;
  size_t cap_ = 0, mask_ = 0, size_ = 0;
};

}  // namespace wearmap::detail
