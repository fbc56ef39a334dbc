// libFuzzer target: read_reference() on a .yaml file.
#include "fuzz_common.hpp"
#include "wearmap/io/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static wearmap::fuzz::InputFile file("reference", ".yaml");
  const auto& path = file.write(data, size);
  wearmap::fuzz::expect_error_or_success([&] { (void)wearmap::read_reference(path); });
  return 0;
}
