// A synthetic courtyard (walls and posts) rendered as polar radar scans from known poses,
// shared by the baseline tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <utility>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro::testing {

// Walls of a courtyard and a few posts, as 2-D segments/points.
struct Scene {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls = {
      {{-30, -25}, {40, -25}}, {{40, -25}, {40, 30}}, {{40, 30}, {-30, 30}},
      {{-30, 30}, {-30, -25}}, {{5, 8}, {15, 12}},    {{-12, -10}, {-6, 2}}};
  std::vector<Eigen::Vector2d> posts = {{20, -10}, {-18, 15}, {10, 22}, {30, 5}, {-5, -18}};
};

// Range of the first surface along a ray from o in direction d.
inline double cast(const Scene& s, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  double best = 1e9;
  for (const auto& [a, b] : s.walls) {
    const Eigen::Vector2d e = b - a;
    Eigen::Matrix2d M;
    M << d, -e;
    if (std::abs(M.determinant()) < 1e-12) continue;
    const Eigen::Vector2d tu = M.inverse() * (a - o);
    if (tu(0) > 0 && tu(1) >= 0 && tu(1) <= 1) best = std::min(best, tu(0));
  }
  for (const auto& p : s.posts) {
    const Eigen::Vector2d q = p - o;
    const double t = q.dot(d), perp = (q - t * d).norm();
    if (t > 0 && perp < 0.4) best = std::min(best, t);
  }
  return best;
}

// The sensor at `pose` for the whole sweep, or, with a motion, moving from `pose` by
// (dx, dy, dtheta) * a / 400 at azimuth a (constant velocity over the sweep).
inline PolarScan render(const Scene& s, const Eigen::Isometry2d& pose, std::int64_t t0_us,
                        const Eigen::Vector3d& sweep_motion = Eigen::Vector3d::Zero()) {
  PolarScan scan;
  scan.num_bins = 2000;
  scan.range_resolution_m = 0.05;
  scan.intensity.assign(400 * 2000, 20);
  for (int a = 0; a < 400; ++a) {
    const double az = 2 * M_PI * a / 400.0;
    scan.azimuth_t_us.push_back(t0_us + 625 * a);
    scan.encoder.push_back(std::uint16_t(14 * a));
    scan.azimuth_rad.push_back(az);
    const double f = a / 400.0;
    Eigen::Isometry2d P = pose;
    P.translate(f * sweep_motion.head<2>());
    P.rotate(f * sweep_motion.z());
    const Eigen::Vector2d d = P.linear() * Eigen::Vector2d(std::cos(az), std::sin(az));
    const double r = cast(s, P.translation(), d);
    if (r < 99) {
      const int b = int(std::lround(r / 0.05));
      for (int k = -1; k <= 1; ++k)
        if (b + k >= 0 && b + k < 2000) scan.row(a)[b + k] = std::uint8_t(k == 0 ? 150 : 100);
    }
  }
  scan.t_us = t0_us;
  return scan;
}

}  // namespace tiro::testing
