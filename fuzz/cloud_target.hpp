#pragma once
// One libFuzzer target per cloud format: read_cloud() on the input written with the given extension.
#include <cmath>

#include "fuzz_common.hpp"
#include "wearmap/io/cloud_io.hpp"

namespace wearmap::fuzz {

inline int fuzz_cloud(const char* ext, const uint8_t* data, size_t size) {
  static InputFile file("cloud", ext);
  const auto& path = file.write(data, size);
  expect_error_or_success([&] {
    ReadStats stats;
    const PointCloud cloud = read_cloud(path, &stats);
    check_cloud(cloud);
    // "Non-finite points are dropped on read" (cloud_io.hpp).
    for (const auto& p : cloud.xyz)
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
        fail("read_cloud returned a non-finite point");
  });
  return 0;
}

}  // namespace wearmap::fuzz

#define WEARMAP_CLOUD_FUZZER(ext)                                          \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    return wearmap::fuzz::fuzz_cloud(ext, data, size);                     \
  }
