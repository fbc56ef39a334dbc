// Whole-run accuracy: ATE / RPE against groundtruth.tum, the paper's Table 5 check against
// reference.yaml on the output map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <thread>
#include <span>
#include <vector>

#include "voxel_hash.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap {
namespace {

// The map points of the reference boxes: box k's points are points[begin[k], begin[k + 1]).
struct BoxPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<size_t> begin;
  std::span<const Eigen::Vector3d> of(size_t k) const { return {points.data() + begin[k], begin[k + 1] - begin[k]}; }
};

// The map points in each reference box once moved by T_dst_map (the boxes are in the dst frame),
// moved into dst: box 2 i + s holds what in_box selects for refs[i].between[s] from the whole moved
// map, in the map's order, without moving or copying the map (5.3 M points on the 65 s walk).
// With threads > 1 the map is split into that many contiguous ranges: each range lists its
// candidates and counts its points per box, then writes them at its offsets (the same lists).
BoxPoints reference_box_points(const PointCloud& map, const std::vector<ReferenceDistance>& refs,
                               const Eigen::Isometry3d& T_dst_map, int threads) {
  std::vector<const Box*> ref_boxes;  // in the dst frame
  for (const auto& ref : refs)
    for (const Box& b : ref.between) ref_boxes.push_back(&b);
  const size_t nb = ref_boxes.size();
  BoxPoints out;
  out.begin.assign(nb + 1, 0);
  if (nb == 0 || map.empty()) return out;
  const Eigen::Isometry3d T_map_dst = T_dst_map.inverse();
  std::vector<Eigen::AlignedBox3d> boxes;  // each box's bounding box in the map frame, padded
  for (const Box* b : ref_boxes) {
    Eigen::AlignedBox3d bb;
    for (int i = 0; i < 8; ++i)
      bb.extend(T_map_dst * Eigen::Vector3d(i & 1 ? b->max.x() : b->min.x(), i & 2 ? b->max.y() : b->min.y(),
                                            i & 4 ? b->max.z() : b->min.z()));
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-6);
    boxes.emplace_back(bb.min() - pad, bb.max() + pad);
  }
  // A coarse x-y grid over the padded boxes' union lists the boxes touching each cell: a point
  // tests only its cell's boxes (most cells have none: the boxes are thin slabs at a few walls). A
  // point inside one is moved as transform_in_place moves it and tested against that box exactly.
  Eigen::AlignedBox3d all;
  for (const auto& b : boxes) all.extend(b);
  constexpr double kCell_m = 0.5;
  const Eigen::Vector2d lo = all.min().head<2>();
  const int nx = static_cast<int>(std::min(256.0, std::floor((all.max().x() - lo.x()) / kCell_m) + 1));
  const int ny = static_cast<int>(std::min(256.0, std::floor((all.max().y() - lo.y()) / kCell_m) + 1));
  const double inv_x = nx / std::max(all.max().x() - lo.x(), 1e-9), inv_y = ny / std::max(all.max().y() - lo.y(), 1e-9);
  const auto cell = [](double v, double v0, double inv, int n) {  // v >= v0 for a point in `all`: truncation = floor
    return std::min(static_cast<int>((v - v0) * inv), n - 1);
  };
  // The cells' box lists in one array (cell c: in_cell[first[c], first[c + 1])), so a point of an
  // empty cell reads two neighbouring words (the 256 x 256 vectors were 1.5 MB of headers).
  const size_t ncells = size_t(nx) * size_t(ny);
  std::vector<uint32_t> first(ncells + 1, 0), in_cell;
  const auto for_cells = [&](size_t k, const auto& f) {
    for (int y = cell(boxes[k].min().y(), lo.y(), inv_y, ny); y <= cell(boxes[k].max().y(), lo.y(), inv_y, ny); ++y)
      for (int x = cell(boxes[k].min().x(), lo.x(), inv_x, nx); x <= cell(boxes[k].max().x(), lo.x(), inv_x, nx); ++x)
        f(size_t(y) * size_t(nx) + size_t(x));
  };
  for (size_t k = 0; k < boxes.size(); ++k) for_cells(k, [&](size_t c) { ++first[c + 1]; });
  for (size_t c = 0; c < ncells; ++c) first[c + 1] += first[c];
  in_cell.resize(first[ncells]);
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (size_t k = 0; k < boxes.size(); ++k) for_cells(k, [&](size_t c) { in_cell[fill[c]++] = static_cast<uint32_t>(k); });
  const Eigen::Matrix3d R = T_dst_map.linear();
  const Eigen::Vector3d t = T_dst_map.translation();

  const size_t n = map.size();
  const size_t parts = std::clamp<size_t>(static_cast<size_t>(std::max(threads, 1)), 1, std::max<size_t>(1, n >> 16));
  struct Part {
    std::vector<uint32_t> candidates;
    std::vector<size_t> at;  // per box: its count, then where its next point goes
  };
  std::vector<Part> part(parts);
  const auto run = [parts](const auto& f) {  // f(j) for each part, part j > 0 on its own thread
    std::vector<std::thread> helpers;
    for (size_t j = 1; j < parts; ++j) helpers.emplace_back(f, j);
    f(size_t{0});
    for (auto& h : helpers) h.join();
  };
  // f(k, q) for each box k holding the map point p moved to q, in box order. Only the boxes of p's
  // cell whose padded bounding box holds p are tested: the 1 um pad is far above the rounding of
  // the move (~1e-15 of the coordinates), so no other box can hold q.
  const auto for_boxes = [&](const Eigen::Vector3d& p, const auto& f) {
    if (!all.contains(p)) return;
    const size_t c = size_t(cell(p.y(), lo.y(), inv_y, ny)) * size_t(nx) + size_t(cell(p.x(), lo.x(), inv_x, nx));
    bool moved = false;
    Eigen::Vector3d q = Eigen::Vector3d::Zero();  // set before use (moved); zeroed for g++ 12's -Wmaybe-uninitialized
    for (uint32_t j = first[c]; j < first[c + 1]; ++j) {  // a cell's list is in box order
      const uint32_t k = in_cell[j];
      if (!boxes[k].contains(p)) continue;
      if (!moved) q = R * p + t, moved = true;
      if (in_box(q, *ref_boxes[k])) f(k, q);
    }
  };
  run([&](size_t j) {
    Part& pj = part[j];
    pj.at.assign(nb, 0);
    for (size_t i = n * j / parts, i1 = n * (j + 1) / parts; i < i1; ++i) {
      bool hit = false;
      for_boxes(map.xyz[i], [&](uint32_t k, const Eigen::Vector3d&) { ++pj.at[k], hit = true; });
      if (hit) pj.candidates.push_back(static_cast<uint32_t>(i));
    }
  });
  size_t total = 0;
  for (size_t k = 0; k < nb; ++k) {
    out.begin[k] = total;
    for (Part& pj : part) {
      const size_t c = pj.at[k];
      pj.at[k] = total;
      total += c;
    }
  }
  out.begin[nb] = total;
  out.points.reserve(total);  // one buffer on huge pages: the walls' slabs hold a good part of the map
  detail::advise_huge_pages(out.points.data(), total * sizeof(Eigen::Vector3d));
  out.points.resize(total);
  run([&](size_t j) {
    Part& pj = part[j];
    for (const uint32_t i : pj.candidates)
      for_boxes(map.xyz[i], [&](uint32_t k, const Eigen::Vector3d& q) { out.points[pj.at[k]++] = q; });
  });
  return out;
}

// reference_box_points of a map that may be on disk: each chunk's box points, appended box by box
// (the same lists as of the whole map: a chunk is a contiguous range of the map's order).
BoxPoints reference_box_points(const ChunkedCloud& map, const std::vector<ReferenceDistance>& refs,
                               const Eigen::Isometry3d& T_dst_map, int threads) {
  if (map.in_memory()) return reference_box_points(map.memory(), refs, T_dst_map, threads);
  std::vector<std::vector<Eigen::Vector3d>> boxes(2 * refs.size());
  map.for_each_chunk([&](const PointCloud& chunk) {
    const BoxPoints part = reference_box_points(chunk, refs, T_dst_map, threads);
    for (size_t k = 0; k < boxes.size(); ++k) boxes[k].insert(boxes[k].end(), part.of(k).begin(), part.of(k).end());
  });
  BoxPoints out;
  out.begin.push_back(0);
  for (const auto& b : boxes) out.points.insert(out.points.end(), b.begin(), b.end()), out.begin.push_back(out.points.size());
  return out;
}

// The checks of the reference distances, refs[i] from boxes 2 i and 2 i + 1, the refs shared out
// over `threads` threads (each check on its own: the same results in the same order).
std::vector<ReferenceCheck> reference_checks(const BoxPoints& bp, const std::vector<ReferenceDistance>& refs, int threads) {
  std::vector<ReferenceCheck> checks(refs.size());
  const size_t parts = std::clamp<size_t>(static_cast<size_t>(std::max(threads, 1)), 1, std::max<size_t>(1, refs.size()));
  const auto f = [&](size_t j) {
    for (size_t i = j; i < refs.size(); i += parts) checks[i] = check_reference_distance(bp.of(2 * i), bp.of(2 * i + 1), refs[i]);
  };
  std::vector<std::thread> helpers;
  for (size_t j = 1; j < parts; ++j) helpers.emplace_back(f, j);
  f(0);
  for (auto& h : helpers) h.join();
  return checks;
}

}  // namespace

void evaluate_run(RunResult& r, const Recording& rec) { evaluate_run_threads(r, rec, r.config.num_threads); }

void evaluate_run_threads(RunResult& r, const Recording& rec, int threads) {
  RunEvaluation& e = r.evaluation;
  if (rec.groundtruth && !rec.groundtruth->empty() && r.trajectory.size() >= 2) {
    e.has_groundtruth = true;
    e.ate_aligned = compute_ate(r.trajectory, *rec.groundtruth, true);
    e.ate_raw = compute_ate(r.trajectory, *rec.groundtruth, false);
    e.rpe = compute_rpe(r.trajectory, *rec.groundtruth, {1.0, 2.0, 5.0, 10.0});
  }
  if (!rec.reference.empty() && !r.map.empty()) {
    e.has_reference = true;
    // Without a control pose the map is in the first sweep's frame: place it with the trajectory
    // alignment (like georeferencing on control points) before measuring the reference distances.
    e.reference_via_groundtruth = !rec.rig.initial_pose && e.has_groundtruth;
    const Eigen::Isometry3d T = e.reference_via_groundtruth ? e.ate_aligned.T_gt_est : Eigen::Isometry3d::Identity();
    const BoxPoints points = reference_box_points(r.map, rec.reference, T, threads);
    std::vector<ReferenceCheck> checks = reference_checks(points, rec.reference, threads);
    e.reference = summarize_reference(std::move(checks));
  }
}

}  // namespace wearmap
