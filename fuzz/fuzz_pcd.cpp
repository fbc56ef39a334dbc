// libFuzzer target: read_cloud() on a .pcd file.
#include "cloud_target.hpp"

WEARMAP_CLOUD_FUZZER(".pcd")
