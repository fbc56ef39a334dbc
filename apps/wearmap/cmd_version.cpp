// `wearmap version`: build information.
#include <iostream>

#include "command.hpp"

namespace {
wearmap::cli::Runner setup(CLI::App& sub) {
  return [] {
    std::cout << "wearmap 0.1.0\n";
    return 0;
  };
}
const bool registered = wearmap::cli::register_command({"version", "Print the version", setup});
}  // namespace
