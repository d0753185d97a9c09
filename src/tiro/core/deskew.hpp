// Motion compensation: every point is moved into the radar frame at the scan's EARLIEST
// azimuth time, using the orientation at its own azimuth time (3-D, rotation from the IMU) and
// the translation implied by the current velocity estimate (the paper's future work, on by
// default).
#pragma once

#include <functional>
#include <vector>

#include "tiro/core/kstrongest.hpp"

namespace tiro {

struct DeskewConfig {
  /// Rotate points with the slerped IMU orientation. Default true (the paper's 3-D deskew).
  bool rotation = true;
  /// Also translate points by v * (t - t0). Default true. The paper deskews rotation only and
  /// leaves translation as future work (method tiro-rotation-deskew keeps it that way). Without
  /// it a sweep is sheared by v x T_sweep (0.3-1.5 m at 1.3-6 m/s and 4 Hz) along the direction
  /// of travel; in turns the shear of the scan and of the older scans in its submap point in
  /// different directions, and the registered translation leans sideways. On 21 sessions of both
  /// simulators it cut the KITTI 2-D median on 6 of 7 kinds (independent ditch 1.16 -> 0.81 %,
  /// quarries 1.22/1.27 -> 0.96/1.00 %, tiro red 0.37 -> 0.32 %; docs/benchmark.md, session 10)
  /// for about 1.5 ms per scan.
  bool translation = true;
  /// With translation: deskew + registration passes per scan, each pass deskewing with the
  /// velocity the previous pass registered. One pass (the previous scan's velocity) closes a
  /// loop velocity -> deskew -> position -> velocity whose mode alternates in sign without
  /// decaying; each extra pass halves the velocity error instead. Default 3; 1..5.
  int translation_passes = 3;
};

/// rotation_world_radar(t_us): orientation of the radar in the world at t.
/// velocity_world_m_s: radar velocity in the world frame (used only with cfg.translation).
/// Returns the points in the frame at t0 = min point time; t0 is written to *t0_us.
std::vector<RadarPoint> deskew_points(
    const std::vector<RadarPoint>& points,
    const std::function<Eigen::Matrix3d(std::int64_t)>& rotation_world_radar,
    const Eigen::Vector3d& velocity_world_m_s, const DeskewConfig& cfg,
    std::int64_t* t0_us = nullptr);

}  // namespace tiro
