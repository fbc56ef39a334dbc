#pragma once
// Outputs are written to a temporary name beside the target and renamed on commit(), so a crash or
// an error never leaves a half-written file under the final name (STYLE.md 7).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace wearmap {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target, bool binary = true);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks the stream, renames over the target. Throws wearmap::Error on failure.
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Convenience: write a whole string atomically.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// Reads a whole file; throws wearmap::Error naming the file when it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace wearmap
