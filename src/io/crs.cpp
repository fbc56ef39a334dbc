#include "wearmap/io/crs.hpp"

#include <proj.h>

#include "wearmap/core/error.hpp"

namespace wearmap {

namespace {
struct Context {
  PJ_CONTEXT* ctx = proj_context_create();
  ~Context() { proj_context_destroy(ctx); }
};
struct Obj {
  PJ* pj;
  ~Obj() {
    if (pj) proj_destroy(pj);
  }
};

std::string id_of(PJ* pj) {
  const char* auth = proj_get_id_auth_name(pj, 0);
  const char* code = proj_get_id_code(pj, 0);
  return auth && code ? std::string(auth) + ":" + code : "";
}

bool metric(PJ_TYPE t) {
  return t == PJ_TYPE_PROJECTED_CRS || t == PJ_TYPE_COMPOUND_CRS || t == PJ_TYPE_ENGINEERING_CRS ||
         t == PJ_TYPE_GEOCENTRIC_CRS;
}
}  // namespace

Crs resolve_crs(const std::string& user, const std::string& what) {
  Context c;
  proj_log_level(c.ctx, PJ_LOG_NONE);
  Obj o{proj_create(c.ctx, user.c_str())};
  if (!o.pj || !proj_is_crs(o.pj))
    throw usage_error(what, "'" + user + "' is not a coordinate reference system PROJ knows (e.g. EPSG:25832)");
  const PJ_TYPE type = proj_get_type(o.pj);
  if (!metric(type))
    throw usage_error(what, "'" + user + "' (" + proj_get_name(o.pj) +
                                ") is not projected: the map's coordinates are metres (e.g. a UTM zone)");
  const char* const options[] = {"MULTILINE=NO", nullptr};
  const char* wkt = proj_as_wkt(c.ctx, o.pj, PJ_WKT1_GDAL, options);
  if (!wkt) wkt = proj_as_wkt(c.ctx, o.pj, PJ_WKT2_2019, options);  // (compound CRSs without a WKT1 form)
  if (!wkt) throw usage_error(what, "'" + user + "': PROJ gives no WKT for it");
  Crs out;
  out.wkt = wkt;
  out.name = proj_get_name(o.pj);
  out.id = id_of(o.pj);
  return out;
}

std::string describe_crs_wkt(const std::string& wkt) {
  Context c;
  proj_log_level(c.ctx, PJ_LOG_NONE);
  Obj o{proj_create(c.ctx, wkt.c_str())};
  if (!o.pj) return "";
  return Crs{wkt, proj_get_name(o.pj), id_of(o.pj)}.label();
}

}  // namespace wearmap
