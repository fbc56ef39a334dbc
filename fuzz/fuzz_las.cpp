// libFuzzer target: read_cloud() on a .las file.
#include "cloud_target.hpp"

WEARMAP_CLOUD_FUZZER(".las")
