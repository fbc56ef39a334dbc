#pragma once
// Internal: the bytes of a whole file for one parse, read with read() into a per-thread buffer
// that is reused file after file (the reading stage reads two sweep files every 0.1 s). Replaces a
// memory map per file: its first touch faulted every page and its munmap flushed the TLBs of the
// other cores (an IPI per file, expensive in this VM); a copy out of the page cache into memory
// that is already mapped is cheaper. Files of 64 MB and more are still mapped. Throws Error naming
// the file.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace wearmap::io {

class FileBytes {
 public:
  explicit FileBytes(const std::string& path);
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  std::string_view bytes() const { return view_; }

 private:
  bool* busy_ = nullptr;                    // the thread's buffer's flag while this object holds it
  std::unique_ptr<std::vector<char>> own_;  // a nested read on the same thread, or a huge file
  void* map_ = nullptr;                     // a file of >= 64 MB is mapped instead
  size_t map_bytes_ = 0;
  std::string_view view_;
};

}  // namespace wearmap::io
