#pragma once
// Internal to the mapping part: an open-addressing set of packed voxel keys (the evaluation map's
// "first point per voxel" test). The full block key is in the table entry (key + 1; 0 is empty, so
// zeroed memory is an empty table), so a lookup reads one array only (a SlotTable entry holds a
// fingerprint whose match must be confirmed in the caller's record array: a second cache miss per
// point in a table of millions of voxels). Linear probing, load <= 1/2.
#include <cstdint>

#include "voxel_hash.hpp"

namespace wearmap::detail {

// Packed voxel keys (KeyPacker::pack: 21 bits per axis) stored as blocks of 4 x 4 x 4 voxels with
// a 64-bit occupancy mask each. A surface fills several voxels of a block, and a sweep's centroids come in voxel
// order, so neighbouring lookups share a table entry: 16 bytes per occupied block instead of 8 per
// voxel (a table a few times smaller: fewer cache and TLB misses in a map of millions of voxels).
class VoxelBlockSet {
 public:
  static constexpr uint64_t kLow2 = 3 | (uint64_t{3} << 21) | (uint64_t{3} << 42);
  static uint64_t block_of(uint64_t key) { return key & ~kLow2; }
  static uint64_t hash_of(uint64_t key) { return mix64(block_of(key)); }
  static int bit_of(uint64_t key) {
    return static_cast<int>((key & 3) | (((key >> 21) & 3) << 2) | (((key >> 42) & 3) << 4));
  }

  size_t size() const { return size_; }  // voxels
  size_t memory_bytes() const { return cap_ * sizeof(Entry); }
  void clear() { *this = VoxelBlockSet(); }
  // Room for n more voxels (at most n more blocks) without growing: insert_hashed() needs it.
  void reserve_more(size_t n) {
    if (2 * (blocks_ + n) > cap_) grow(blocks_ + n);
  }
  void prefetch(uint64_t h) const {
    if (cap_) __builtin_prefetch(&entries_[h & mask_]);
  }
  // Inserts key (h = hash_of(key)); true when it was not in the set.
  bool insert_hashed(uint64_t key, uint64_t h) {
    const uint64_t b = block_of(key) + 1;
    const uint64_t bit = uint64_t{1} << bit_of(key);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      Entry& e = entries_[i];
      if (e.block1 == b) {
        if (e.mask & bit) return false;
        e.mask |= bit;
        ++size_;
        return true;
      }
      if (e.block1 == 0) {
        e = {b, bit};
        ++blocks_, ++size_;
        return true;
      }
    }
  }

 private:
  struct Entry {
    uint64_t block1;  // the block's key + 1 (0: empty)
    uint64_t mask;    // its occupied voxels
  };
  void grow(size_t n) {
    size_t cap = cap_ == 0 ? 1024 : cap_ * 2;
    while (2 * n > cap) cap *= 2;
    ZeroedBuffer buf(cap * sizeof(Entry));
    Entry* fresh = static_cast<Entry*>(buf.data());
    const size_t mask = cap - 1;
    for (size_t j = 0; j < cap_; ++j) {
      const Entry& e = entries_[j];
      if (e.block1 == 0) continue;
      size_t i = mix64(e.block1 - 1) & mask;
      while (fresh[i].block1 != 0) i = (i + 1) & mask;
      fresh[i] = e;
    }
    buf_ = std::move(buf);
    entries_ = fresh;
    cap_ = cap;
    mask_ = mask;
  }

  ZeroedBuffer buf_;
  Entry* entries_ = nullptr;
  size_t cap_ = 0, mask_ = 0, size_ = 0, blocks_ = 0;
};

}  // namespace wearmap::detail
