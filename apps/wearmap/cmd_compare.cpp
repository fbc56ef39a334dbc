// `wearmap compare INPUT --out DIR`: the paper's four cases (scan-to-scan / scan-to-map x IMU
// off / on) on one recording: Table 4 as table.md / table.csv, a combined report.html, and each
// case's run in a subfolder. Exit codes as `wearmap run` (130 when interrupted).
#include <atomic>
#include <cstdio>
#include <iostream>
#include <map>

#include "command.hpp"
#include "run_cli.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/compare.hpp"
#include "wearmap/mapping/outputs.hpp"

namespace {
using namespace wearmap;

cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<cli::RunCliOptions>();
  cli::add_run_options(sub, *o, false);
  return [o] {
    const RunConfig config = cli::resolve_config(*o);
    if (!std::filesystem::exists(o->input)) throw wearmap::Error(o->input, "input does not exist");
    wearmap::CreatedDirGuard out_dir(o->out, wearmap::prepare_output_dir(o->out, o->force));
    const RecordingOptions ropt = cli::recording_options(*o, config.num_threads);
    const std::string input = o->input;
    cli::install_sigint();
    const std::vector<CompareRow> rows =
        run_compare([&] { return open_recording(input, ropt); }, config, o->out, cli::progress_options("wearmap compare"));
    out_dir.keep();
    if (cli::stderr_is_tty()) std::fprintf(stderr, "\n");
    std::cout << compare_table_md(rows) << "outputs in " << o->out << "\n";
    for (const auto& r : rows)
      if (r.interrupted || cli::g_stop) {
        std::cerr << "wearmap: interrupted: wrote the cases finished so far\n";
        return 130;
      }
    return 0;
  };
}
const bool registered =
    cli::register_command({"compare", "The paper's four registration cases on one recording (Table 4)", setup});
}  // namespace
