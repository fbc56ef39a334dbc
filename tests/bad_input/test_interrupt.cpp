// SIGINT during `wearmap run` (issue 7, "nothing lost"): exit 130, one line saying it was
// interrupted and after how many sweeps, consistent partial outputs, no temporary files.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_harness.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/tum.hpp"

namespace wearmap::bad_input {
namespace {

// CPU seconds (user + system) used so far by process `pid`, from /proc/PID/stat; < 0 once it is gone.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream f(stat.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && f >> field; ++i) {  // fields 14 and 15: utime, stime (clock ticks)
    if (i == 3 && field == "Z") return -1.0;
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / double(::sysconf(_SC_CLK_TCK));
}

// Starts `wearmap args...` (stdout, stderr to files), sends SIGINT once it has used `cpu_s` CPU
// seconds (load-independent progress: several sweeps, far from the end), returns the exit status.
int run_and_interrupt(const std::vector<std::string>& args, const fs::path& out, const fs::path& err, double cpu_s,
                      bool* signalled) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(WEARMAP_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(WEARMAP_CLI, argv.data());
    ::_exit(127);
  }
  *signalled = false;
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    if (cpu_seconds(pid) >= cpu_s) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGINT);
  *signalled = true;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(Interrupt, SigintStopsTheRunCleanlyWithAConsistentPartialTrajectory) {
  const fs::path dir = fs::temp_directory_path() / ("wearmap-sigint-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path data = dir / "walk", out = dir / "out";
  const CliResult sim = run_cli(dir, {"simulate", "--out", data.string(), "--duration", "40", "--seed", "4",
                                      "--no-vertical"});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  // 400 sweeps take ~4.7 CPU seconds (user + sys, measured in session 5; 200 sweeps took 15-20 in
  // session 2): 1 CPU second is far from both ends (at 2 s of a 20 s walk the run finished first
  // once under load).
  bool signalled = false;
  const int status = run_and_interrupt({"run", data.string(), "--out", out.string()}, dir / "run.out",
                                       dir / "run.err", 1.0, &signalled);
  ASSERT_TRUE(signalled) << "the run ended before it could be interrupted";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  const std::string err = slurp(dir / "run.err");
  EXPECT_EQ(WEXITSTATUS(status), 130) << err;
  const auto lines = lines_of(err);
  ASSERT_EQ(lines.size(), 1u) << err;
  EXPECT_EQ(lines[0].rfind("wearmap: interrupted after ", 0), 0u) << lines[0];

  std::ifstream sj(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(sj);
  EXPECT_TRUE(s["interrupted"].get<bool>());
  const size_t read = s["sweeps"]["read"].get<size_t>(), registered = s["sweeps"]["registered"].get<size_t>();
  EXPECT_GT(read, 2u);
  EXPECT_LT(read, 400u);
  EXPECT_NE(lines[0].find("after " + std::to_string(read) + " sweeps"), std::string::npos) << lines[0];
  // trajectory.tum holds exactly the processed sweeps, frames.csv one row per sweep read.
  const Trajectory traj = read_tum(out / "trajectory.tum");
  EXPECT_EQ(traj.size(), registered);
  EXPECT_EQ(lines_of(slurp(out / "frames.csv")).size(), read + 1);
  EXPECT_EQ(read_cloud(out / "map.las").size(), s["map_points"].get<size_t>());
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left: " << e.path();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wearmap::bad_input
