#pragma once
// Deterministic parallel reduction over source points: the points are cut into fixed chunks (the
// chunk size does not depend on the thread count), each chunk is reduced on its own accumulator in
// parallel, and the chunk results are summed in chunk order. The result is bit-identical for every
// num_threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>
#include <vector>

#include "optimizer.hpp"

namespace wearmap {

inline constexpr size_t kReductionChunk = 512;

// The arena for num_threads workers, or nullptr for a serial reduction (num_threads <= 1).
inline std::unique_ptr<tbb::task_arena> make_arena(int num_threads) {
  return num_threads > 1 ? std::make_unique<tbb::task_arena>(num_threads) : nullptr;
}

// chunk_fn(size_t begin, size_t end, Linearization& acc) adds points [begin, end) to acc (a fresh
// accumulator per chunk). arena == nullptr: serial. The caller owns the arena (make_arena) so that
// it is created once per alignment.
template <typename ChunkFn>
Linearization reduce_chunks(size_t n, tbb::task_arena* arena, const ChunkFn& chunk_fn) {
  const size_t num_chunks = (n + kReductionChunk - 1) / kReductionChunk;
  std::vector<Linearization> partial(num_chunks);
  auto chunk = [&](size_t c) { chunk_fn(c * kReductionChunk, std::min(n, (c + 1) * kReductionChunk), partial[c]); };
  if (!arena || num_chunks <= 1) {
    for (size_t c = 0; c < num_chunks; ++c) chunk(c);
  } else {
    arena->execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, num_chunks, 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t c = r.begin(); c < r.end(); ++c) chunk(c);
      });
    });
  }
  Linearization total;
  for (const auto& p : partial) total += p;
  total.finish();
  return total;
}

// fn(size_t i, Linearization& acc) adds point i to acc.
template <typename PointFn>
Linearization reduce_points(size_t n, tbb::task_arena* arena, const PointFn& fn) {
  return reduce_chunks(n, arena, [&](size_t begin, size_t end, Linearization& acc) {
    for (size_t i = begin; i < end; ++i) fn(i, acc);
  });
}

}  // namespace wearmap
