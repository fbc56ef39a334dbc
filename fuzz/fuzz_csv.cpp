// libFuzzer target: read_cloud() on a .csv file.
#include "cloud_target.hpp"

WEARMAP_CLOUD_FUZZER(".csv")
