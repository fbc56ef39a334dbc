#include "wearmap/core/point_cloud.hpp"

#include "wearmap/core/error.hpp"

namespace wearmap {

void PointCloud::reserve(size_t n) {
  xyz.reserve(n);
  if (has_intensity()) intensity.reserve(n);
  if (has_ring()) ring.reserve(n);
  if (has_time()) time.reserve(n);
  if (has_sweep()) sweep.reserve(n);
  for (auto& e : extra) e.values.reserve(n);
}

void PointCloud::clear() { *this = PointCloud(); }

namespace {
template <typename T>
void select_into(const std::vector<T>& in, std::vector<T>& out, const std::vector<size_t>& idx) {
  if (in.empty()) return;
  out.resize(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) out[i] = in[idx[i]];
}
template <typename T>
void append_into(std::vector<T>& dst, size_t dst_n, const std::vector<T>& src, size_t src_n) {
  if (dst.empty() && src.empty()) return;
  dst.resize(dst_n, T{});
  if (src.empty()) dst.resize(dst_n + src_n, T{});
  else dst.insert(dst.end(), src.begin(), src.end());
}
}  // namespace

PointCloud PointCloud::select(const std::vector<size_t>& indices) const {
  PointCloud out;
  select_into(xyz, out.xyz, indices);
  select_into(intensity, out.intensity, indices);
  select_into(ring, out.ring, indices);
  select_into(time, out.time, indices);
  select_into(sweep, out.sweep, indices);
  for (const auto& e : extra) {
    ExtraField f{e.name, {}};
    select_into(e.values, f.values, indices);
    out.extra.push_back(std::move(f));
  }
  return out;
}

void PointCloud::append(const PointCloud& other) {
  const size_t n = size(), m = other.size();
  append_into(intensity, n, other.intensity, m);
  append_into(ring, n, other.ring, m);
  append_into(time, n, other.time, m);
  append_into(sweep, n, other.sweep, m);
  for (const auto& oe : other.extra) {
    ExtraField* mine = nullptr;
    for (auto& e : extra) if (e.name == oe.name) mine = &e;
    if (!mine) {
      extra.push_back({oe.name, std::vector<double>(n, 0.0)});
      mine = &extra.back();
    }
    mine->values.insert(mine->values.end(), oe.values.begin(), oe.values.end());
  }
  for (auto& e : extra) e.values.resize(n + m, 0.0);
  xyz.insert(xyz.end(), other.xyz.begin(), other.xyz.end());
}

void PointCloud::check_consistent() const {
  const size_t n = size();
  auto check = [n](size_t m, const char* name) {
    if (m != 0 && m != n)
      throw Error("", std::string("point cloud attribute '") + name + "' has " + std::to_string(m) +
                          " values for " + std::to_string(n) + " points");
  };
  check(intensity.size(), "intensity");
  check(ring.size(), "ring");
  check(time.size(), "time");
  check(sweep.size(), "sweep");
  for (const auto& e : extra) check(e.values.size(), e.name.c_str());
}

const ExtraField* PointCloud::find_extra(const std::string& name) const {
  for (const auto& e : extra)
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace wearmap
