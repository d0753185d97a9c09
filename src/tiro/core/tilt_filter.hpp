// Tilt filter (paper Eq. 1): a point's vertical displacement under the roll/pitch of the
// relative rotation q_r between the current scan and the submap gives a Cauchy weight; points
// below tau_tilt are dropped because at that height they hit different geometry.
#pragma once

#include <vector>

#include "tiro/core/kstrongest.hpp"

namespace tiro {

struct TiltFilterConfig {
  /// Default false: the paper's filter, evaluated on both simulators, costs accuracy. Without it
  /// KITTI 2-D is better or equal on every kind checked (median over seeds): independent ditch
  /// 1.22 -> 0.67 % (seed 1), quarries about a fifth better, tiro's quarry 1.76 -> 1.45 %,
  /// orange 0.75 -> 0.70 %, flat runs unchanged (docs/benchmark.md, session 11). Why: under a
  /// relative tilt its Cauchy weight falls with range, so the registration leans on the near
  /// points, and near a ramp those are terrain intersections that move with the vehicle; and
  /// within theta_tilt (the tilt-proximity search) the hard threshold drops hardly a point.
  /// Method `tiro-tilt-filter` switches it on; the paper itself did not ablate it.
  bool enabled = false;
  /// Cauchy scale, metres. Default 3.5 (Table I); >0. Larger tolerates more vertical offset.
  double gamma_m = 3.5;
  /// Hard weight threshold. Default 0.8 (Table I) in (0, 1]; with gamma 3.5 keeps |dd| <= 1.75 m.
  double tau_tilt = 0.8;
  /// true (the paper): kept points carry their Cauchy weight into the registration. false: the
  /// hard threshold only, kept points weigh 1. The weight falls with |dd|, which grows with
  /// range under a tilt difference, so it shifts the registration's trust toward near points
  /// (see docs/benchmark.md, "The earlier tuning checked on both worlds").
  bool cauchy_weights = true;
};

/// Delta d: height of the point above the submap's scan plane after rotating it by the
/// roll/pitch part of R_submap_scan (yaw does not change heights). Metres, >= 0.
double vertical_displacement_m(const Eigen::Vector3d& p_scan, const Eigen::Matrix3d& R_submap_scan);

inline double cauchy_weight(double dd_m, double gamma_m) {
  const double u = dd_m / gamma_m;
  return 1.0 / (1.0 + u * u);
}

struct WeightedPoints {
  std::vector<RadarPoint> points;
  std::vector<double> weights;
};

/// Weights every point and drops those with w < tau_tilt. Disabled: all kept with weight 1.
WeightedPoints apply_tilt_filter(const std::vector<RadarPoint>& points,
                                 const Eigen::Matrix3d& R_submap_scan, const TiltFilterConfig& cfg);

}  // namespace tiro
