#pragma once
// Helpers for the io tests: a fresh temporary directory per test, raw file writing, and running
// external programs (the wearmap CLI, node) with captured output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap::test {
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("wearmap-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }
  // Number of directory entries (to check that failed writes leave no file, not even a temp).
  size_t entries() const {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(path_)) ++n;
    return n;
  }

 private:
  fs::path path_;
};

inline void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <typename T>
std::string raw(T v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs a shell command line; stdout / stderr captured through files in dir.
inline RunResult run(const std::string& cmd, const fs::path& dir) {
  const fs::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string line = cmd + " >" + o.string() + " 2>" + e.string();
  const int status = std::system(line.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(o);
  r.err = read_bytes(e);
  fs::remove(o);
  fs::remove(e);
  return r;
}

inline std::string js_dir() { return std::string(WEARMAP_SOURCE_DIR) + "/tests/js"; }
// Empty when node and tests/js/node_modules are present, else the reason to skip.
inline std::string node_missing() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node is not installed";
  if (!fs::exists(js_dir() + "/node_modules/@loaders.gl/las") || !fs::exists(js_dir() + "/node_modules/lzfjs"))
    return "tests/js/node_modules missing: run scripts/install-deps.sh (or npm install in tests/js)";
  return "";
}

// A synthetic cloud with every attribute, coordinates around `center`.
inline PointCloud random_cloud(size_t n, const Eigen::Vector3d& center, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.xyz.push_back(center + Eigen::Vector3d(u(rng), u(rng), u(rng) * 0.2));
    c.intensity.push_back(static_cast<float>(i % 256));
    c.ring.push_back(static_cast<uint16_t>(i % 16));
    c.time.push_back(1.7e9 + 1e-5 * static_cast<double>(i));
    c.sweep.push_back(static_cast<uint32_t>(i / 100));
  }
  ExtraField e{"reflectivity", {}};
  for (size_t i = 0; i < n; ++i) e.values.push_back(u(rng));
  c.extra.push_back(e);
  return c;
}

}  // namespace wearmap::test
