#include "wearmap/registration/settings.hpp"

#include "wearmap/core/error.hpp"

namespace wearmap {

RegistrationMethod method_from_string(const std::string& name) {
  if (name == "ndt") return RegistrationMethod::Ndt;
  if (name == "icp" || name == "point-to-point") return RegistrationMethod::Icp;
  if (name == "point-to-plane") return RegistrationMethod::PointToPlane;
  throw usage_error("method", "unknown registration method '" + name + "' (ndt, icp, point-to-plane)");
}

std::string to_string(RegistrationMethod method) {
  switch (method) {
    case RegistrationMethod::Ndt: return "ndt";
    case RegistrationMethod::Icp: return "icp";
    case RegistrationMethod::PointToPlane: return "point-to-plane";
  }
  return "unknown";
}

}  // namespace wearmap
