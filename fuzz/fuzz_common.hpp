#pragma once
// Shared by the libFuzzer targets. The parsers take paths, so each input is written to a
// per-process file in /dev/shm (right extension) and the parser is called on it.
// A wearmap::Error is the expected outcome for bad input; any other exception (std::bad_alloc from
// an unchecked declared size, std::out_of_range, ...) is a bug and aborts so libFuzzer keeps the input.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "wearmap/core/error.hpp"
#include "wearmap/core/point_cloud.hpp"

namespace wearmap::fuzz {

// The input as a file named /dev/shm/wearmap-fuzz-<pid>-<tag><ext>, removed at process exit.
class InputFile {
 public:
  InputFile(const std::string& tag, const std::string& ext)
      : path_("/dev/shm/wearmap-fuzz-" + std::to_string(::getpid()) + "-" + tag + ext) {}
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& write(const uint8_t* data, size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", path_.c_str());
      std::abort();
    }
    return path_;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz: BUG: %s\n", what);
  std::abort();
}

// Runs f(); wearmap::Error is fine, anything else aborts with the exception's message.
template <typename F>
void expect_error_or_success(F&& f) {
  try {
    f();
  } catch (const wearmap::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: BUG: non-wearmap exception: %s\n", e.what());
    std::abort();
  } catch (...) {
    fail("unknown exception type");
  }
}

// A successful read must give a cloud whose attributes match its size (point_cloud.hpp).
inline void check_cloud(const PointCloud& cloud) {
  try {
    cloud.check_consistent();
  } catch (const wearmap::Error& e) {
    std::fprintf(stderr, "fuzz: BUG: inconsistent cloud from a successful read: %s\n", e.what());
    std::abort();
  }
}

}  // namespace wearmap::fuzz
