// CFEAR-3 baseline on synthetic polar scans of a known scene.
#include <gtest/gtest.h>

#include <cmath>

#include "tiro/core/cfear.hpp"
#include "tiro/core/geometry.hpp"
#include "synthetic_polar.hpp"

using namespace tiro;

using tiro::testing::Scene;
using tiro::testing::render;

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
