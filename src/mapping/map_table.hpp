#pragma once
// Internal to the mapping part: the output map's key -> slot table. Like SlotTable (voxel_hash.hpp:
// 8-byte entries, 32-bit fingerprint + slot, linear probing, zeroed memory is empty) but the home
// position is the TOP bits of the hash, which are also the top bits of the stored fingerprint: a
// grow places every entry from the entry alone, in one streaming pass, without reading the voxel's
// record for its key (with SlotTable's low-bit positions each grow read every record of the map at
// random: 15% of the merge time in bench_map). The top-bit order also makes a grow's writes
// nearly sequential.
//
// (Tried: home positions aligned to groups of 8 entries, one cache line, with the voxels of a
// 2 x 2 x 2 brick in one group so a voxel's neighbours are found in a line already fetched: the
// bricks' clusters made the linear-probe runs long at load 3/4, the merge 2x slower in bench_map.)
#include <cstdint>
#include <cstring>
#include <utility>

#include "voxel_hash.hpp"

namespace wearmap::detail {

class MapTable {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  explicit MapTable(unsigned max_load_percent = 75) : load_pct_(max_load_percent) {}

  // The slot of key (hash h = mix64(key)); when absent, inserts it as new_slot (and sets
  // *inserted). key_of(slot) returns the full key stored by the caller. Requires reserve().
  template <class KeyOf>
  uint32_t find_or_insert(uint64_t key, uint64_t h, uint32_t new_slot, const KeyOf& key_of, bool* inserted) {
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    for (size_t i = home(fp);; i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) {
        entries_[i] = (uint64_t{fp} << 32) | (uint64_t{new_slot} + 1);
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
  void reserve(size_t n) {
    if (100 * n <= load_pct_ * cap_) return commit_next(n);
    unsigned bits = cap_ == 0 ? 10 : bits_ + 1;
    while (100 * n > load_pct_ * (size_t{1} << bits)) ++bits;
    grow(bits);
  }

  // Software prefetch of the home position of hash h.
  void prefetch(uint64_t h) const {
    if (cap_) __builtin_prefetch(&entries_[home(static_cast<uint32_t>(h >> 32))]);
  }
  // The slot of the first entry with h's fingerprint in h's probe run, looking at most kPeek entries
  // (a likely hit, to prefetch its record), else kNone.
  uint32_t peek(uint64_t h) const {
    if (cap_ == 0) return kNone;
    constexpr int kPeek = 4;
    const uint32_t fp = static_cast<uint32_t>(h >> 32);
    size_t i = home(fp);
    for (int k = 0; k < kPeek; ++k, i = (i + 1) & mask_) {
      const uint64_t e = entries_[i];
      if (e == kEmpty) return kNone;
      if (static_cast<uint32_t>(e >> 32) == fp) return slot_of(e);
    }
    return kNone;
  }

  size_t size() const { return size_; }
  // Empties the table, keeping its memory (a spilled map refills it: no fresh pages to clear again).
  void clear() {
    if (cap_) std::memset(entries_, 0, cap_ * sizeof(uint64_t));
    size_ = 0;
  }
  size_t memory_bytes() const { return cap_ * sizeof(uint64_t) + next_committed_; }

 private:
  static constexpr uint64_t kEmpty = 0;  // an entry is (fingerprint << 32) | (slot + 1)
  static uint32_t slot_of(uint64_t e) { return static_cast<uint32_t>(e) - 1; }
  size_t home(uint32_t fp) const { return fp >> shift_; }  // the fingerprint's top bits

  // Over the last 1/8 of the growth before a grow, the next (twice as large) table is allocated and
  // its pages committed in proportion to n. Committing fresh pages is most of a grow's cost on this
  // project's VM (the page clearing: ~0.6 GB/s), and the grow stops the map thread while the
  // pipeline's queues fill and the other stages wait: 65 s walk, the 4 M -> 8 M grow took 155 ms
  // with one core idle. Spread, the same clearing runs beside the other stages. The memory is at most
  // what the grow itself takes (both tables), only earlier.
  void commit_next(size_t n) {
    const size_t limit = load_pct_ * cap_ / 100, start = limit - limit / 8;
    if (cap_ == 0 || n <= start || bits_ >= 32) return;
    const size_t bytes = (cap_ * 2) * sizeof(uint64_t);
    if (next_.bytes() != bytes) next_ = ZeroedBuffer(bytes), next_committed_ = 0;
    const size_t want = static_cast<size_t>(static_cast<double>(bytes) * double(n - start) / double(limit - start));
    if (want > next_committed_) next_.commit(next_committed_, want), next_committed_ = want;
  }

  void grow(unsigned bits) {
    const size_t cap = size_t{1} << bits, mask = cap - 1;
    const unsigned shift = 32 - bits;
    ZeroedBuffer buf = next_.bytes() == cap * sizeof(uint64_t) ? std::move(next_) : ZeroedBuffer(cap * sizeof(uint64_t));
    next_ = ZeroedBuffer();
    next_committed_ = 0;
    uint64_t* fresh = static_cast<uint64_t*>(buf.data());
    for (size_t j = 0; j < cap_; ++j) {
      const uint64_t e = entries_[j];
      if (e == kEmpty) continue;
      size_t i = static_cast<size_t>(e >> 32) >> shift;
      while (fresh[i] != kEmpty) i = (i + 1) & mask;
      fresh[i] = e;
    }
    buf_ = std::move(buf);
    entries_ = fresh;
    cap_ = cap;
    mask_ = mask;
    bits_ = bits;
    shift_ = shift;
  }

  size_t load_pct_;
  ZeroedBuffer buf_;
  ZeroedBuffer next_;  // the next grow's table, being committed (commit_next)
  size_t next_committed_ = 0;
  uint64_t* entries_ = nullptr;
  size_t cap_ = 0, size_ = 0, mask_ = 0;
  unsigned bits_ = 0, shift_ = 32;
};

}  // namespace wearmap::detail
