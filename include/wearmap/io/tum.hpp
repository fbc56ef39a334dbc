#pragma once
// TUM trajectory files: one line per pose 't tx ty tz qx qy qz qw' (evo-compatible), '#' comments.
#include <filesystem>

#include "wearmap/core/trajectory.hpp"

namespace wearmap {

Trajectory read_tum(const std::filesystem::path& path);  // throws naming file:line on bad lines
void write_tum(const std::filesystem::path& path, const Trajectory& trajectory);  // atomic

}  // namespace wearmap
