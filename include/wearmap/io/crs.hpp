#pragma once
// Coordinate reference systems through PROJ: a user's CRS ("EPSG:25832", a PROJ string or WKT) as
// the OGC WKT a LAS 1.4 file carries, and the name of a CRS a file carries.
#include <string>

namespace wearmap {

struct Crs {
  std::string wkt;   // OGC WKT 1 (GDAL flavour, one line), as LAS 1.4's WKT VLR holds it
  std::string name;  // e.g. "ETRS89 / UTM zone 32N"
  std::string id;    // e.g. "EPSG:25832" ("" when PROJ knows no identifier)
  // "EPSG:25832 (ETRS89 / UTM zone 32N)", or the name alone: what PLY's comment and `info` show.
  std::string label() const { return id.empty() ? name : id + " (" + name + ")"; }
};

// Throws usage_error(what, ...) for a CRS PROJ does not know, or one whose axes are not metres
// (a geographic CRS: a map's coordinates are metres in a projected, compound or local one).
Crs resolve_crs(const std::string& user, const std::string& what = "crs");

// The label of the CRS a WKT describes (any kind); "" when PROJ cannot read it.
std::string describe_crs_wkt(const std::string& wkt);

}  // namespace wearmap
