#pragma once
// Runs the real `wearmap` CLI (WEARMAP_CLI) and checks the error contract of STYLE.md 7: exit 1 or
// 2, no signal, exactly one stderr line `wearmap: error: ...` naming the file and the problem.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace wearmap::bad_input {

namespace fs = std::filesystem;

struct CliResult {
  int exit_code = -1;
  int signal = 0;  // nonzero when the CLI died from a signal (a crash)
  std::string out, err;
  std::string command;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `wearmap args...` with stdout / stderr captured in dir.
inline CliResult run_cli(const fs::path& dir, const std::vector<std::string>& args) {
  CliResult r;
  r.command = WEARMAP_CLI;
  for (const auto& a : args) (r.command += ' ') += quote(a);
  const fs::path out = dir / ".cli.out", err = dir / ".cli.err";
  const int status = std::system((r.command + " >" + quote(out) + " 2>" + quote(err) + " </dev/null").c_str());
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  // system() runs sh: a child killed by a signal shows as exit 128 + signal.
  if (r.exit_code > 128) r.signal = r.exit_code - 128;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

inline std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// The one-line error contract; every needle must appear in that line (case-sensitive).
inline void expect_error(const CliResult& r, std::initializer_list<std::string> needles) {
  SCOPED_TRACE(r.command);
  EXPECT_EQ(r.signal, 0) << "crashed; stderr:\n" << r.err;
  EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code << "; stderr:\n" << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << "stderr must be exactly one line:\n" << r.err;
  EXPECT_EQ(lines[0].rfind("wearmap: error: ", 0), 0u) << lines[0];
  for (const auto& n : needles) EXPECT_NE(lines[0].find(n), std::string::npos) << "'" << n << "' missing in: " << lines[0];
}

// A documented, counted skip: exit 0 and a `wearmap: warning:` line containing every needle.
inline void expect_warning(const CliResult& r, std::initializer_list<std::string> needles) {
  SCOPED_TRACE(r.command);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  bool found = false;
  for (const auto& l : lines_of(r.err)) {
    EXPECT_TRUE(l.rfind("wearmap: warning: ", 0) == 0 || l.empty()) << "unexpected stderr line: " << l;
    bool all = l.rfind("wearmap: warning: ", 0) == 0;
    for (const auto& n : needles) all = all && l.find(n) != std::string::npos;
    found = found || all;
  }
  EXPECT_TRUE(found) << "no warning with the expected words in:\n" << r.err;
}

// Nothing (half-)written: the path is absent, or an empty folder; no temp files beside it.
inline void expect_no_output(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    EXPECT_TRUE(fs::is_empty(p)) << p << " holds a partial output";
  } else {
    EXPECT_FALSE(fs::exists(p, ec)) << p << " was written although the command failed";
  }
  if (fs::is_directory(p.parent_path(), ec)) {
    for (const auto& e : fs::directory_iterator(p.parent_path())) {
      EXPECT_EQ(e.path().filename().string().find(p.filename().string().append(".")), std::string::npos)
          << "temporary file left: " << e.path();
    }
  }
}

// An ASCII PCD of the given points (x y z), NaN / Inf written as PCL does ("nan", "inf").
inline std::string ascii_pcd(const std::vector<std::array<double, 3>>& pts) {
  std::ostringstream s;
  s << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << pts.size()
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << pts.size() << "\nDATA ascii\n";
  for (const auto& p : pts) s << p[0] << " " << p[1] << " " << p[2] << "\n";
  return s.str();
}

// A closed box room (walls, floor, ceiling) seen from inside: well-conditioned for registration.
inline std::vector<std::array<double, 3>> room_points(double dx = 0.0) {
  std::vector<std::array<double, 3>> v;
  for (double a = -4; a <= 4; a += 0.25)
    for (double b = -1.5; b <= 1.5; b += 0.25) {
      v.push_back({-5 - dx, a, b});
      v.push_back({6 - dx, a * 0.8, b});
      v.push_back({a - dx, -4.5, b});
      v.push_back({a * 1.2 - dx, 3.5, b});
      v.push_back({a - dx, b * 2, -1.6});
      v.push_back({a - dx, b * 2, 2.1});
    }
  return v;
}

}  // namespace wearmap::bad_input
