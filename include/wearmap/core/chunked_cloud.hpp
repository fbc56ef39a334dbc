#pragma once
// A point cloud read chunk by chunk: in memory, or in a file on disk (an output map larger than
// its memory budget: `map_memory_mb`). Writers, views and checks of a map go through chunks, so a
// map on disk is never whole in memory.
//
// On disk the points are fixed records (x y z time as double, intensity float, sweep uint32) in an
// unnamed file: created and unlinked at once, it lives as long as the cloud (and its copies, which
// share it) and leaves nothing behind, not even when the process is killed.
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <memory>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

class ChunkedCloud {
 public:
  ChunkedCloud();                 // empty, in memory
  explicit ChunkedCloud(PointCloud cloud);  // in memory
  // In memory without a copy: `cloud` must outlive the result and its copies.
  static ChunkedCloud borrow(const PointCloud& cloud);

  size_t size() const;
  bool empty() const { return size() == 0; }
  bool in_memory() const;
  // The cloud itself (in memory only; throws std::logic_error on disk).
  const PointCloud& memory() const;
  // The bounding box of the points (empty when there are none; on disk: kept as they were written).
  Eigen::AlignedBox3d bounds() const;
  // One point (at the origin) with the cloud's attributes: what writers take their fields from.
  PointCloud prototype() const;
  // f(chunk) for consecutive chunks in the cloud's order: in memory the whole cloud once, on disk at
  // most max_points points a chunk (0: the cloud's chunk size, Writer::chunk_points), in a buffer
  // reused between the calls.
  void for_each_chunk(const std::function<void(const PointCloud&)>& f, size_t max_points = 0) const;
  PointCloud load() const;  // the whole cloud in memory

  // Appends points to a cloud on disk, in a file in `dir`; attributes: time and sweep always,
  // intensity when with_intensity (missing ones are written as 0).
  class Writer {
   public:
    Writer(const std::filesystem::path& dir, bool with_intensity);
    ~Writer();
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;
    void append(const PointCloud& points);
    // The chunk size of the finished cloud (default 2^18 points, 10 MiB; tests make it small).
    void chunk_points(size_t n);
    ChunkedCloud finish();  // the cloud of everything appended; the writer is then spent

   private:
    struct State;
    std::unique_ptr<State> s_;
  };

 private:
  struct Storage;
  explicit ChunkedCloud(std::shared_ptr<const Storage> s) : s_(std::move(s)) {}
  std::shared_ptr<const Storage> s_;
};

// An unnamed temporary file in dir (created and unlinked at once): its descriptor; throws
// wearmap::Error naming dir when it cannot be created.
int open_unnamed_file(const std::filesystem::path& dir);
// write() / pread() of all n bytes, throwing wearmap::Error(where, ...) on failure or a short read.
void write_all(int fd, const void* data, size_t n, const std::string& where);
void read_all_at(int fd, void* data, size_t n, size_t offset, const std::string& where);

}  // namespace wearmap
