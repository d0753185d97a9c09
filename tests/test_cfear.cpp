// CFEAR-3 baseline on synthetic polar scans of a known scene.
#include <gtest/gtest.h>

#include <cmath>

#include "tiro/core/cfear.hpp"
#include "tiro/core/geometry.hpp"

using namespace tiro;

namespace {

// Walls of a courtyard and a few posts, as 2-D segments/points.
struct Scene {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls = {
      {{-30, -25}, {40, -25}}, {{40, -25}, {40, 30}}, {{40, 30}, {-30, 30}},
      {{-30, 30}, {-30, -25}}, {{5, 8}, {15, 12}},    {{-12, -10}, {-6, 2}}};
  std::vector<Eigen::Vector2d> posts = {{20, -10}, {-18, 15}, {10, 22}, {30, 5}, {-5, -18}};
};

// Range of the first surface along a ray from o in direction d.
double cast(const Scene& s, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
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

PolarScan render(const Scene& s, const Eigen::Isometry2d& pose, std::int64_t t0_us) {
  PolarScan scan;
  scan.num_bins = 2000;
  scan.range_resolution_m = 0.05;
  scan.intensity.assign(400 * 2000, 20);
  for (int a = 0; a < 400; ++a) {
    const double az = 2 * M_PI * a / 400.0;
    scan.azimuth_t_us.push_back(t0_us + 625 * a);
    scan.encoder.push_back(std::uint16_t(14 * a));
    scan.azimuth_rad.push_back(az);
    const Eigen::Vector2d d = pose.linear() * Eigen::Vector2d(std::cos(az), std::sin(az));
    const double r = cast(s, pose.translation(), d);
    if (r < 99) {
      const int b = int(std::lround(r / 0.05));
      for (int k = -1; k <= 1; ++k)
        if (b + k >= 0 && b + k < 2000) scan.row(a)[b + k] = std::uint8_t(k == 0 ? 150 : 100);
    }
  }
  scan.t_us = t0_us;
  return scan;
}

}  // namespace

TEST(Cfear, SurfacesOfAStraightWallHaveItsNormal) {
  std::vector<Eigen::Vector2d> pts;
  for (double x = 0; x < 20; x += 0.1) pts.emplace_back(x, 5.0 + 0.01 * std::sin(7 * x));
  const auto surf = CfearOdometry::surfaces(pts, CfearConfig{});
  ASSERT_FALSE(surf.empty());
  for (const auto& s : surf) {
    EXPECT_NEAR(std::abs(s.normal.y()), 1.0, 1e-3);
    EXPECT_NEAR(s.mean.y(), 5.0, 0.02);
  }
}

TEST(Cfear, RecoversAKnownMotionBetweenTwoScans) {
  const Scene scene;
  CfearConfig cfg;
  cfg.features.k = 3;
  CfearOdometry odom(cfg);
  Eigen::Isometry2d p0 = Eigen::Isometry2d::Identity();
  Eigen::Isometry2d p1 = Eigen::Isometry2d::Identity();
  p1.linear() = Eigen::Rotation2Dd(deg2rad(2.0)).toRotationMatrix();
  p1.translation() << 0.6, 0.25;
  odom.add_scan(render(scene, p0, 0));
  const auto r = odom.add_scan(render(scene, p1, 250000));
  EXPECT_EQ(r.diag.status, ScanStatus::kRegistered) << r.diag.failure;
  const Eigen::Isometry3d& T = r.pose.T_world_body;  // identity extrinsic: body = radar
  EXPECT_NEAR(T.translation().x(), 0.6, 0.05);
  EXPECT_NEAR(T.translation().y(), 0.25, 0.05);
  EXPECT_NEAR(rad2deg(heading_of(T.linear())), 2.0, 0.2);
}
