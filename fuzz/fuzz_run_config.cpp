// libFuzzer target: load_run_config() + validate() on a run.yaml. A config that loads and
// validates must also print back (to_yaml / to_json) and load again to the same YAML.
#include "fuzz_common.hpp"
#include "wearmap/mapping/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static wearmap::fuzz::InputFile file("run", ".yaml");
  static wearmap::fuzz::InputFile again("run-again", ".yaml");
  const auto& path = file.write(data, size);
  wearmap::fuzz::expect_error_or_success([&] {
    const wearmap::RunConfig config = wearmap::load_run_config(path);
    wearmap::validate(config);
    const std::string yaml = wearmap::to_yaml(config);
    (void)wearmap::to_json(config);
    again.write(reinterpret_cast<const uint8_t*>(yaml.data()), yaml.size());
    try {
      if (wearmap::to_yaml(wearmap::load_run_config(again.path())) != yaml)
        wearmap::fuzz::fail("to_yaml -> load_run_config does not round-trip");
    } catch (const wearmap::Error& e) {
      std::fprintf(stderr, "fuzz: BUG: to_yaml output does not load: %s\n%s\n", e.what(), yaml.c_str());
      std::abort();
    }
  });
  return 0;
}
