#pragma once
// Internal to the mapping part: voxel keys and an open-addressing hash from a packed voxel key to a
// dense slot (the index of the voxel's record, in insertion order).
//
// Why not std::unordered_map: a node per voxel (~60 bytes with the bucket array) and two dependent
// cache misses per lookup. Here a table entry is 8 bytes (32-bit fingerprint of the key's hash +
// 32-bit slot), linear probing, load <= 1/2 (or as set); the caller keeps the full key in its slot record and
// confirms a fingerprint match there (the record is touched anyway to accumulate the point).
#include <sys/mman.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <optional>
#include <utility>
#include <vector>

#include "wearmap/core/rounding.hpp"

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
    return pack(floor_i64(q.x()), floor_i64(q.y()), floor_i64(q.z()));
  }
  // Centre of the voxel of key k (requires origin).
  Eigen::Vector3d centre(uint64_t k) const { return *origin + (unpack(k).array() + 0.5).matrix() / inv; }
};

// Zero-filled memory. Blocks of >= 4 MB are mmap'ed 2 MB-aligned with transparent huge pages
// requested: the output map (tens of MB) is accessed at random, and with 4 KB pages nearly every
// access would also miss the TLB and every first touch fault.
class ZeroedBuffer {
 public:
  ZeroedBuffer() = default;
  explicit ZeroedBuffer(size_t bytes) : bytes_(bytes) {
    if (bytes == 0) return;
    constexpr size_t kHuge = size_t{2} << 20;
    if (bytes >= 2 * kHuge) {
      map_bytes_ = (bytes + kHuge - 1) / kHuge * kHuge + kHuge;
      void* p = ::mmap(nullptr, map_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      base_ = p;
      data_ = reinterpret_cast<void*>((reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1));
      ::madvise(data_, map_bytes_ - kHuge, MADV_HUGEPAGE);  // a hint: ignored where THP is off
    } else {
      data_ = std::calloc(bytes, 1);
      if (!data_) throw std::bad_alloc();
    }
  }
  ~ZeroedBuffer() { release(); }
  ZeroedBuffer(ZeroedBuffer&& o) noexcept { *this = std::move(o); }
  ZeroedBuffer& operator=(ZeroedBuffer&& o) noexcept {
    if (this != &o) {
      release();
      base_ = std::exchange(o.base_, nullptr);
      data_ = std::exchange(o.data_, nullptr);
      map_bytes_ = std::exchange(o.map_bytes_, 0);
      bytes_ = std::exchange(o.bytes_, 0);
    }
    return *this;
  }
  void* data() const { return data_; }
  size_t bytes() const { return bytes_; }
  // Commits the pages of [from, to) by writing a zero into each (a first touch: the page fault that
  // clears the page, 2 MB at a time with huge pages); for memory that is still all zero.
  void commit(size_t from, size_t to) const {
    volatile char* p = static_cast<char*>(data_);
    for (size_t o = from; o < std::min(to, bytes_); o += 4096) p[o] = 0;
  }

 private:
  void release() {
    if (base_) ::munmap(base_, map_bytes_);
    else std::free(data_);
    base_ = data_ = nullptr;
    map_bytes_ = bytes_ = 0;
  }
  void* base_ = nullptr;  // mmap'ed (else data_ is calloc'ed)
  void* data_ = nullptr;
  size_t map_bytes_ = 0, bytes_ = 0;
};

// Asks for transparent huge pages on the whole 2 MB pages inside [p, p + bytes) of memory not yet
// touched (a large reserve() is mmap'ed by glibc): each first touch of a 4 KB page is a page fault,
// and on this project's VM a fault is expensive (the cloud of the 65 s walk's map: 54k of them).
inline void advise_huge_pages(const void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t a = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t b = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);  // a hint: ignored where THP is off
}

inline uint64_t mix64(uint64_t k) {  // splitmix64 finalizer: voxel keys are highly regular
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

// The inverse of mix64 (splitmix64's finalizer is a bijection of 64-bit values): a caller that keeps
// the hash of a key keeps the key.
constexpr uint64_t inverse_mod_2_64(uint64_t a) {  // a odd; Newton: each step doubles the correct bits
  uint64_t x = a;  // correct to 3 bits (a * a = 1 mod 8)
  for (int i = 0; i < 5; ++i) x *= 2 - a * x;
  return x;
}
inline uint64_t unmix64(uint64_t h) {
  constexpr uint64_t kInv1 = inverse_mod_2_64(0xbf58476d1ce4e5b9ULL), kInv2 = inverse_mod_2_64(0x94d049bb133111ebULL);
  static_assert(kInv1 * 0xbf58476d1ce4e5b9ULL == 1 && kInv2 * 0x94d049bb133111ebULL == 1);
  h ^= (h >> 31) ^ (h >> 62);
  h *= kInv2;
  h ^= (h >> 27) ^ (h >> 54);
  h *= kInv1;
  h ^= (h >> 30) ^ (h >> 60);
  return h;
}

class SlotTable {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  // max_load_percent: 50 by default (NnGrid); bench_map's same-run copy of the session-4 output map
  // uses 75 (the output map itself now has MapTable, map_table.hpp).
  explicit SlotTable(unsigned max_load_percent = 50) : load_pct_(max_load_percent) {}

  // The slot of key, or kNone. key_of(slot) returns the full key stored by the caller.
  template <class KeyOf>
  uint32_t find(uint64_t key, const KeyOf& key_of) const {
    if (cap_ == 0) return kNone;
    const uint64_t h = mix64(key);
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) return kNone;
      if (static_cast<uint32_t>(e >> 32) == fp && key_of(slot_of(e)) == key) return slot_of(e);
    }
  }

  // The slot of key; when absent, inserts it as new_slot (and sets *inserted).
  template <class KeyOf>
  uint32_t find_or_insert(uint64_t key, uint32_t new_slot, const KeyOf& key_of, bool* inserted) {
    if (100 * (size_ + 1) > load_pct_ * cap_) grow(key_of, size_ + 1);
    return find_or_insert_hashed(key, mix64(key), new_slot, key_of, inserted);
  }

  // The same with h = mix64(key) computed by the caller; requires reserve() for the insertion.
  template <class KeyOf>
  uint32_t find_or_insert_hashed(uint64_t key, uint64_t h, uint32_t new_slot, const KeyOf& key_of, bool* inserted) {
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) {
        entries_[i] = (static_cast<uint64_t>(fp) << 32) | (uint64_t{new_slot} + 1);
        ++size_;
        *inserted = true;
        return new_slot;
      }
      if (static_cast<uint32_t>(e >> 32) == fp && key_of(slot_of(e)) == key) {
        *inserted = false;
        return slot_of(e);
      }
    }
  }

  // Room for n keys in total without growing.
  template <class KeyOf>
  void reserve(size_t n, const KeyOf& key_of) {
    if (100 * n > load_pct_ * cap_) grow(key_of, n);
  }

  // Software prefetch of the first probe of hash h (batched inserts hide the memory latency: the
  // table is tens of MB, one random DRAM access per point otherwise).
  void prefetch(uint64_t h) const {
    if (cap_) __builtin_prefetch(&entries_[h & mask_]);
  }
  // The slot in the first probe position of h when its fingerprint matches (a likely hit), else kNone.
  uint32_t peek(uint64_t h) const {
    if (cap_ == 0) return kNone;
    const uint64_t e = entries_[h & mask_];
    return e != kEmpty && static_cast<uint32_t>(e >> 32) == static_cast<uint32_t>(h >> 32) ? slot_of(e) : kNone;
  }

  size_t size() const { return size_; }
  size_t memory_bytes() const { return cap_ * sizeof(uint64_t); }

 private:
  // An entry is (fingerprint << 32) | (slot + 1): 0 is empty, so fresh zeroed memory is an empty
  // table (no fill pass).
  static constexpr uint64_t kEmpty = 0;
  static uint32_t slot_of(uint64_t e) { return static_cast<uint32_t>(e) - 1; }

  template <class KeyOf>
  void grow(const KeyOf& key_of, size_t n) {
    size_t cap = cap_ == 0 ? 1024 : cap_ * 2;
    while (100 * n > load_pct_ * cap) cap *= 2;
    ZeroedBuffer buf(cap * sizeof(uint64_t));
    uint64_t* fresh = static_cast<uint64_t*>(buf.data());
    const size_t mask = cap - 1;
    for (size_t j = 0; j < cap_; ++j) {
      const uint64_t e = entries_[j];
      if (e == kEmpty) continue;
      size_t i = mix64(key_of(slot_of(e))) & mask;
      while (fresh[i] != kEmpty) i = (i + 1) & mask;
      fresh[i] = e;
    }
    buf_ = std::move(buf);
    entries_ = fresh;
    cap_ = cap;
    mask_ = mask;
  }

  size_t load_pct_ = 50;
  ZeroedBuffer buf_;
  uint64_t* entries_ = nullptr;
  size_t cap_ = 0, size_ = 0, mask_ = 0;
};

}  // namespace wearmap::detail
