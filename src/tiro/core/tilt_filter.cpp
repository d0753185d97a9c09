#include "tiro/core/tilt_filter.hpp"

#include <cmath>

namespace tiro {

double vertical_displacement_m(const Eigen::Vector3d& p, const Eigen::Matrix3d& R_submap_scan) {
  // Row 2 of R gives the height in the submap frame; the point's own z (from 3-D deskew) is part
  // of the displacement relative to the submap's plane.
  return std::abs(R_submap_scan.row(2).dot(p));
}

WeightedPoints apply_tilt_filter(const std::vector<RadarPoint>& points,
                                 const Eigen::Matrix3d& R_submap_scan,
                                 const TiltFilterConfig& cfg) {
  WeightedPoints out;
  out.points.reserve(points.size());
  out.weights.reserve(points.size());
  for (const auto& p : points) {
    const double w =
        cfg.enabled ? cauchy_weight(vertical_displacement_m(p.p, R_submap_scan), cfg.gamma_m) : 1.0;
    if (cfg.enabled && w < cfg.tau_tilt) continue;
    out.points.push_back(p);
    out.weights.push_back(cfg.cauchy_weights ? w : 1.0);
  }
  return out;
}

}  // namespace tiro
