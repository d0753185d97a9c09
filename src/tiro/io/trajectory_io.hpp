// Trajectory files: TUM (t x y z qx qy qz qw), KITTI (row-major 3x4 T_world_k, no stamps) and
// the pyboreas odometry submission (t_us + row-major 3x4 T_k_0, the inverse of KITTI's pose).
#pragma once

#include <memory>
#include <string>

#include "tiro/core/types.hpp"

namespace tiro::io {

enum class TrajectoryFormat { kTum, kKitti, kBoreas };
TrajectoryFormat parse_trajectory_format(const std::string& name);  ///< "tum" | "kitti" | "boreas"

/// TUM: timestamps must strictly increase. KITTI: t_s is the line index (no stamps on disk).
/// Boreas: t_s from microseconds, and the pose is inverted back to T_world_k.
Trajectory read_trajectory(const std::string& path, TrajectoryFormat format);
void write_trajectory(const std::string& path, const Trajectory& trajectory,
                      TrajectoryFormat format);

/// Streams poses as they are produced, flushing each line, so a run that fails midway keeps
/// everything written so far.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::string& path, TrajectoryFormat format);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  void write(const StampedPose& pose);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tiro::io
