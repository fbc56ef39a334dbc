// wearmap command-line entry point: dispatches to the registered subcommands and turns every error
// into one line `wearmap: error: ...` with exit code 1 (runtime) or 2 (usage).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <new>

#include "command.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::cli {

std::vector<Command>& commands() {
  static std::vector<Command> table;
  return table;
}

bool register_command(Command cmd) {
  commands().push_back(std::move(cmd));
  return true;
}

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

}  // namespace wearmap::cli

int main(int argc, char** argv) {
  using namespace wearmap;
  CLI::App app{"wearmap: georeferencing of wearable LiDAR + IMU mapping data (NDT scan-to-map)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "wearmap 0.1.0");
  auto& table = cli::commands();
  std::sort(table.begin(), table.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, cli::Runner>> runners;
  for (auto& cmd : table) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    runners.emplace_back(sub, cmd.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "wearmap: error: " << e.what() << " (see wearmap --help)\n";
    return 2;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const Error& e) {
    std::cerr << "wearmap: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::cerr << "wearmap: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "wearmap: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
