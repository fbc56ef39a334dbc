// `wearmap register` end to end on the real hdl32 pair, and its usage errors (exit 2).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "wearmap/core/pose.hpp"

namespace wearmap {
namespace {

const std::string kDir = std::string(WEARMAP_SHARED_DATA) + "/hdl32-pair/";

int run(const std::string& args, std::string* out) {
  FILE* p = popen((std::string(WEARMAP_CLI) + " register " + args + " 2>/dev/null").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RegisterCli, JsonResultWithinFourCentimetresOfTheReference) {
  std::string out;
  ASSERT_EQ(run(kDir + "251371071.pcd " + kDir + "251370668.pcd --json --threads 2", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) M(i, k) = j["T_target_source"][i][k].get<double>();
  std::ifstream f(kDir + "relative.txt");
  Eigen::Matrix4d R;
  for (int i = 0; i < 16; ++i) f >> R(i / 4, i % 4);
  EXPECT_LT(translation_error_m(orthonormalized(M), orthonormalized(R)), 0.04);
  EXPECT_LT(rotation_error_deg(orthonormalized(M), orthonormalized(R)), 0.25);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GT(j["iterations"].get<int>(), 1);
  EXPECT_GT(j["fitness"].get<double>(), 0.8);
  EXPECT_LT(j["rmse_m"].get<double>(), 0.3);
  for (const char* key : {"score", "time_ms", "target_ms"}) EXPECT_TRUE(j.contains(key)) << key;
}

TEST(RegisterCli, UsageErrorsExitTwo) {
  std::string out;
  const std::string files = kDir + "251371071.pcd " + kDir + "251370668.pcd ";
  EXPECT_EQ(run(files + "--neighbors 5", &out), 2);
  EXPECT_EQ(run(files + "--init \"1 2 x\"", &out), 2);
  EXPECT_EQ(run(files + "--method gicp", &out), 2);
  EXPECT_EQ(run(kDir + "missing.pcd " + kDir + "251370668.pcd", &out), 1);
}

}  // namespace
}  // namespace wearmap
