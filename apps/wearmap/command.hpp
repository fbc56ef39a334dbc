#pragma once
// The CLI's command table. Each cmd_*.cpp registers one subcommand at static-initialization time:
//   static const bool registered = wearmap::cli::register_command({"info", "Describe point-cloud files", setup});
// setup() adds the subcommand's options to `sub` and returns the function that runs it (exit code).
// Errors: throw wearmap::Error (exit 1) or wearmap::usage_error (exit 2); main prints one line.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace wearmap::cli {

using Runner = std::function<int()>;
struct Command {
  std::string name;
  std::string description;
  std::function<Runner(CLI::App& sub)> setup;
};

bool register_command(Command cmd);
std::vector<Command>& commands();

// True when stderr is a terminal (progress bars are drawn only then).
bool stderr_is_tty();

}  // namespace wearmap::cli
