#pragma once
// One NDT solve at one resolution (ndt_factor.cpp): the factor against target, optimized from
// T_init with s; align_ndt (ndt_align.cpp) runs it once, or a thinned warm-up and then the full cloud.
#include <Eigen/Geometry>
#include <vector>

#include "wearmap/registration/ndt_map.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {

RegistrationResult align_ndt_stage(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
                                   const Eigen::Isometry3d& T_init, const RegistrationSettings& s);

}  // namespace wearmap
