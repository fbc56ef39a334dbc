// libFuzzer target: read_cloud() on a .ply file.
#include "cloud_target.hpp"

WEARMAP_CLOUD_FUZZER(".ply")
