// libFuzzer target: read_cloud() on a .bin file.
#include "cloud_target.hpp"

WEARMAP_CLOUD_FUZZER(".bin")
