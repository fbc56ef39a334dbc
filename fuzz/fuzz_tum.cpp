// libFuzzer target: read_tum() on a .tum file.
#include "fuzz_common.hpp"
#include "wearmap/io/tum.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static wearmap::fuzz::InputFile file("tum", ".tum");
  const auto& path = file.write(data, size);
  wearmap::fuzz::expect_error_or_success([&] { (void)wearmap::read_tum(path); });
  return 0;
}
