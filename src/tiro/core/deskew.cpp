#include "tiro/core/deskew.hpp"

#include <algorithm>
#include <limits>

namespace tiro {

std::vector<RadarPoint> deskew_points(
    const std::vector<RadarPoint>& points,
    const std::function<Eigen::Matrix3d(std::int64_t)>& rotation_world_radar,
    const Eigen::Vector3d& velocity_world, const DeskewConfig& cfg, std::int64_t* t0_out) {
  std::int64_t t0 = std::numeric_limits<std::int64_t>::max();
  for (const auto& p : points) t0 = std::min(t0, p.t_us);
  if (t0_out) *t0_out = points.empty() ? 0 : t0;
  if (points.empty() || (!cfg.rotation && !cfg.translation)) return points;
  const Eigen::Matrix3d R0t = rotation_world_radar(t0).transpose();
  const Eigen::Vector3d v_r0 = R0t * velocity_world;
  std::vector<RadarPoint> out = points;
  // Points of one azimuth share a time: evaluate the rotation once per distinct stamp.
  std::int64_t cached_t = std::numeric_limits<std::int64_t>::min();
  Eigen::Matrix3d R_rel = Eigen::Matrix3d::Identity();
  for (auto& p : out) {
    if (cfg.rotation && p.t_us != cached_t) {
      R_rel = R0t * rotation_world_radar(p.t_us);
      cached_t = p.t_us;
    }
    if (cfg.rotation) p.p = R_rel * p.p;
    if (cfg.translation) p.p += v_r0 * (double(p.t_us - t0) * 1e-6);
  }
  return out;
}

}  // namespace tiro
