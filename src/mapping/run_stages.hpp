#pragma once
// Internal to the mapping part: the stages of `wearmap run` around the odometry, on their own
// threads when num_threads >= 2 (pipeline.cpp wires them with bounded queues):
//   SweepReader  reads + prepares the next primary sweep and the other LiDARs' sweeps up to its
//                middle (reading ahead of the registration);
//   RunBackend   evaluates each registered sweep and places it (and the other LiDARs' sweeps) in
//                the world as map batches (one thread), then merges the batches into the output
//                map (another), behind the registration: neither feeds back into the odometry.
// Both work in sweep order on their own state, so the results do not depend on the threading.
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "map_builder.hpp"
#include "sweep_eval.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/config.hpp"
#include "wearmap/mapping/odometry.hpp"
#include "wearmap/mapping/sweep_prep.hpp"

namespace wearmap {

struct PreparedSecondary {
  PointCloud body;  // prepared (body frame); times relative to t
  double t = 0.0, duration = 0.0;
};

struct PreparedSweep {
  size_t index = 0;
  double t_sweep = 0.0, duration = 0.0, t_ref = 0.0;  // first point, length, pose time (middle)
  bool has_time = false;
  std::string source;
  PointCloud body;
  double read_ms = 0.0;
  std::vector<PreparedSecondary> secondaries;  // other LiDARs' sweeps starting up to t_ref
};

class SweepReader {
 public:
  SweepReader(Recording& recording, const RunConfig& config);
  // The next primary sweep; false at the end of the stream or after max_sweeps.
  bool next(PreparedSweep& out);
  // After the last primary sweep: the other LiDARs' sweeps starting up to t_end.
  std::vector<PreparedSecondary> remaining(double t_end);

 private:
  LidarConfig lidar(size_t i) const;
  PreparedSecondary prepare_secondary(size_t l);

  Recording& rec_;
  int max_sweeps_;
  SweepPrepSettings prep_;
  size_t k_ = 0;
  Sweep sweep_;
  std::vector<std::optional<Sweep>> ahead_;  // one sweep read ahead per secondary LiDAR
  std::vector<bool> ended_;
};

// What the odometry hands to the back end for one primary sweep.
struct BackendItem {
  bool registered = false;  // false: a skipped sweep (only its secondaries are queued)
  size_t frame = 0;         // position in RunResult::frames
  uint32_t index = 0;       // sweep index
  double t_sweep = 0.0, duration = 0.0, t_ref = 0.0;
  OdometryFrame odometry;
  std::vector<PreparedSecondary> secondaries;
};

struct BackendFrame {  // the back end's part of a FrameRecord
  double rmse_m = FrameRecord::kNaN, rmse_prev_m = FrameRecord::kNaN;
  double inlier_rmse_m = FrameRecord::kNaN, fitness = FrameRecord::kNaN;
  double eval_ms = 0.0, map_ms = 0.0;
};

// Evaluation and map building are independent of each other too. With threads the work is split
// over two: evaluate() then place() (the sweeps put in the world frame and made into map batches)
// on one, insert() (the batches merged into the output map) on the other, so the map's
// memory-bound merge is a stage of its own and the rest of its work sits beside the evaluation.
struct MapBatch {  // a batch for the output map and the frame whose place() made it
  size_t frame = 0;
  bool timed = false;  // counted in the frame's map_ms (finish()'s batches are not)
  CentroidVoxelMap::Batch batch;
};

class RunBackend {
 public:
  // imu: places the other LiDARs' points between the registered poses (MapBuilder); may be null.
  RunBackend(const RunConfig& config, bool use_deskew, int eval_threads, const ImuTrack* imu = nullptr);
  void process(BackendItem& item) {  // all three steps, serially
    evaluate(item);
    place(item, pending_);
    insert_pending();
  }
  void evaluate(const BackendItem& item);
  // Appends the item's batches to out (its secondaries are taken).
  void place(BackendItem& item, std::vector<MapBatch>& out);
  void insert(MapBatch& b);
  // The end of the walk: queues the last secondaries and merges everything still pending (after
  // the stages' threads have ended).
  void finish(std::vector<PreparedSecondary> secondaries);
  void fill(std::vector<FrameRecord>& frames) const;  // copies the evaluation + map timings
  size_t secondary_dropped() const { return builder_.secondary_dropped(); }
  size_t map_memory_bytes() const { return map_.memory_bytes(); }
  void set_map_spill(const std::filesystem::path& dir, size_t budget_bytes) { map_.set_spill(dir, budget_bytes); }
  size_t map_spills() const { return map_.spills(); }
  size_t map_spilled_bytes() const { return map_.spilled_bytes(); }
  size_t evaluation_memory_bytes() const { return evaluator_.memory_bytes(); }
  ChunkedCloud take_map(int num_threads, const Eigen::Isometry3d* T_dst_map) {
    return map_.take_chunked(num_threads, T_dst_map);
  }

 private:
  void insert_pending();
  void take_batches(size_t frame, bool timed, std::vector<MapBatch>& out);

  bool evaluate_;
  SweepEvaluator evaluator_;
  MapBuilder builder_;
  CentroidVoxelMap map_;
  Trajectory trajectory_;            // the same poses as the odometry's, in order
  std::vector<uint32_t> pose_sweep_;  // sweep index of each trajectory pose
  std::vector<MapBatch> pending_;     // process() and finish(): made, not yet inserted
  std::vector<std::pair<size_t, BackendFrame>> evaluated_;  // (frame, eval fields)
  std::vector<std::pair<size_t, double>> placed_ms_, inserted_ms_;  // (frame, map_ms parts)
  // Merged batches on their way back from insert() (the map thread) to place() (the evaluation
  // thread), whose MapBuilder reuses their buffers.
  std::mutex spare_mutex_;
  std::vector<CentroidVoxelMap::Batch> spares_;
};

}  // namespace wearmap
