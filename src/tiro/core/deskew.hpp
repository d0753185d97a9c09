// Motion compensation: every point is moved into the radar frame at the scan's EARLIEST
// azimuth time, using the orientation at its own azimuth time (3-D, rotation from the IMU) and,
// optionally, the translation implied by the current velocity estimate (the paper's future work).
#pragma once

#include <functional>
#include <vector>

#include "tiro/core/kstrongest.hpp"

namespace tiro {

struct DeskewConfig {
  /// Rotate points with the slerped IMU orientation. Default true (the paper's 3-D deskew).
  bool rotation = true;
  /// Also translate points by v * (t - t0). Default false so the paper's method stays intact.
  bool translation = false;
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
