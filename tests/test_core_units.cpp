// Each estimator unit against an analytic case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "test_helpers.hpp"
#include "tiro/core/deskew.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/core/icp2d.hpp"
#include "tiro/core/imu_orientation.hpp"
#include "tiro/core/kstrongest.hpp"
#include "tiro/core/odometry_method.hpp"
#include "tiro/core/submap_store.hpp"
#include "tiro/core/tilt_filter.hpp"
#include "tiro/core/voxel_grid.hpp"

using namespace tiro;

namespace {
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return rad2deg(a.angularDistance(b));
}
}  // namespace

TEST(Madgwick, MatchesClassicReferenceOnRealImuLog) {
  TIRO_NEED_FIXTURE("imu/sensor_data.csv");
  // x-io MadgwickAHRSupdateIMU in double precision, 100 Hz fixed, beta 0.1, identity start.
  std::ifstream in(test::fixture("imu/sensor_data.csv"));
  ASSERT_TRUE(in.good());
  std::string line;
  std::getline(in, line);  // header
  MadgwickFilter f(0.1);
  const std::map<int, Eigen::Quaterniond> ref = {
      {0, {0.999999501, -0.000997335, -0.000062802, 0.000009433}},
      {100, {0.999943883, -0.010585312, -0.000210923, 0.000370297}},
      {1000, {0.999886680, -0.014712105, -0.002463188, 0.002028178}},
      {10000, {-0.998405919, 0.011680212, -0.001340812, 0.055203225}},
      {13513, {-0.998456929, 0.011288347, 0.000286144, 0.054371422}}};
  int idx = 0, checked = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 10u);
    const Eigen::Vector3d gyro = Eigen::Vector3d(v[1], v[2], v[3]) * (M_PI / 180.0);
    f.update(gyro, Eigen::Vector3d(v[4], v[5], v[6]), 0.01);
    if (ref.count(idx)) {
      EXPECT_LT(angle_between(f.orientation(), ref.at(idx).normalized()), 1e-3) << "row " << idx;
      ++checked;
    }
    ++idx;
  }
  EXPECT_EQ(checked, 5);
}

TEST(Madgwick, ConvergesToAKnownStaticTilt) {
  const Eigen::Matrix3d R = from_roll_pitch_yaw(deg2rad(12), deg2rad(-20), 0);
  const Eigen::Vector3d accel = R.transpose() * Eigen::Vector3d(0, 0, 9.81);
  MadgwickFilter f(0.1);
  for (int i = 0; i < 4000; ++i) f.update(Eigen::Vector3d::Zero(), accel, 0.005);
  const Eigen::Vector3d rpy = roll_pitch_yaw(f.orientation().toRotationMatrix());
  EXPECT_NEAR(rad2deg(rpy.x()), 12, 0.05);
  EXPECT_NEAR(rad2deg(rpy.y()), -20, 0.05);
  // The accelerometer initialiser gives the same tilt at once.
  const Eigen::Vector3d rpy0 = roll_pitch_yaw(tilt_from_accel(accel).toRotationMatrix());
  EXPECT_NEAR(rad2deg(rpy0.x()), 12, 1e-9);
  EXPECT_NEAR(rad2deg(rpy0.y()), -20, 1e-9);
}

TEST(Madgwick, CentripetalCompensationKeepsASteadyTurnLevel) {
  // A vehicle on level ground driving a circle: 3 m/s at 0.3 rad/s (10 m radius). The
  // accelerometer feels gravity plus the centripetal 0.9 m/s^2 toward the centre (+y, left).
  // Taken raw as "up", it pulls the filter toward atan(0.9 / 9.81) = 5.2 deg of roll;
  // with gyro x velocity removed it stays level.
  const double v = 3.0, yaw_rate = 0.3, dt = 0.005;
  const Eigen::Vector3d gyro(0, 0, yaw_rate), velocity_body(v, 0, 0);
  const Eigen::Vector3d specific_force(0, v * yaw_rate, 9.81);
  MadgwickFilter raw(0.01), compensated(0.01);
  for (int k = 0; k < 40 * 200; ++k) {  // 40 s
    raw.update(gyro, specific_force, dt);
    compensated.update(gyro, gravity_reference(specific_force, gyro, velocity_body), dt);
  }
  const auto tilt_deg = [](const MadgwickFilter& f) {
    const Eigen::Vector3d up =
        f.orientation().toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
    return rad2deg(std::acos(std::clamp(up.z(), -1.0, 1.0)));
  };
  EXPECT_LT(tilt_deg(compensated), 0.05);
  EXPECT_GT(tilt_deg(raw), 2.5);  // the effect the compensation removes is there (3.8 deg)
  EXPECT_NEAR(gravity_reference(specific_force, gyro, velocity_body).y(), 0.0, 1e-12);
}

TEST(Madgwick, AlongTrackAccelerationIsTheChangeOfSpeedNotOfDirection) {
  // Constant 1.5 m/s whose direction differs by 20 deg between the two half-window means (what
  // a bumpy registration gives): no tangential acceleration. Projecting v2 - v1 on v2 would
  // report 1.5 (1 - cos 20 deg) / 0.5 s = +0.18 m/s^2, the rectification that pitched the
  // attitude in the ruts.
  const double dt = 0.5, a20 = deg2rad(20.0);
  const Eigen::Vector3d v1(1.5, 0, 0), v2(1.5 * std::cos(a20), 1.5 * std::sin(a20), 0);
  EXPECT_NEAR(along_track_acceleration(v1, v2, dt).norm(), 0.0, 1e-12);
  // Speeding up from 1 to 2 m/s along a slope in 0.5 s: 2 m/s^2 along v2.
  const Eigen::Vector3d up_slope = Eigen::Vector3d(1, 0, 0.5).normalized();
  const Eigen::Vector3d a = along_track_acceleration(1.0 * up_slope, 2.0 * up_slope, dt);
  EXPECT_NEAR((a - 2.0 * up_slope).norm(), 0.0, 1e-12);
  // Braking, and the degenerate inputs.
  EXPECT_NEAR(along_track_acceleration(v1, 0.5 * v1, dt).x(), -1.5, 1e-12);
  EXPECT_EQ(along_track_acceleration(v1, Eigen::Vector3d::Zero(), dt), Eigen::Vector3d::Zero());
  EXPECT_EQ(along_track_acceleration(v1, v2, 0.0), Eigen::Vector3d::Zero());
}

TEST(StaticWindow, BiasIsTheMeanGyro) {
  std::vector<ImuSample> s;
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0, 1e-3);
  for (int i = 0; i < 4000; ++i)
    s.push_back(
        {i * 5000LL, Eigen::Vector3d(0.01 + N(rng), -0.02 + N(rng), 0.003 + N(rng)), {0, 0, 9.8}});
  const auto e = estimate_static_window(s, 10.0);
  EXPECT_EQ(e.samples, 2001);  // t <= 10 s
  EXPECT_NEAR(e.gyro_bias_rad_s.x(), 0.01, 1e-4);
  EXPECT_NEAR(e.gyro_bias_rad_s.y(), -0.02, 1e-4);
  EXPECT_NEAR(e.gyro_bias_rad_s.z(), 0.003, 1e-4);
}

TEST(ImuFeed, UpToTheSweepsEndOnTheImusClockAndOneSampleMore) {
  std::vector<ImuSample> imu(10);
  for (int i = 0; i < 10; ++i) imu[i].t_us = 1000 + 5000 * i;  // 200 Hz from 1 ms
  PolarScan scan;
  scan.t_us = 2000;
  scan.azimuth_t_us = {2000, 12000, 21000};  // the sweep ends at 21 ms
  // Synchronised: 1, 6, 11, 16, 21 ms, then 26 ms for the interpolation.
  EXPECT_EQ(imu_feed_end(imu, 0, scan, 0), 6u);
  // The IMU's stamps 10 ms late: up to 31 ms, then 36.
  EXPECT_EQ(imu_feed_end(imu, 0, scan, 10000), 8u);
  // 10 ms early: up to 11 ms, then 16; from a later start nothing is fed twice.
  EXPECT_EQ(imu_feed_end(imu, 0, scan, -10000), 4u);
  EXPECT_EQ(imu_feed_end(imu, 5, scan, -10000), 6u);
  // The end of the log: no sample past it.
  EXPECT_EQ(imu_feed_end(imu, 0, scan, 1000000), 10u);
  EXPECT_EQ(imu_feed_end(imu, 10, scan, 0), 10u);
  // A scan without azimuth stamps ends at its own stamp.
  scan.azimuth_t_us.clear();
  EXPECT_EQ(imu_feed_end(imu, 0, scan, 0), 2u);
}

TEST(OrientationBuffer, SlerpsBetweenSamples) {
  OrientationBuffer b;
  b.push(0, Eigen::Quaterniond::Identity());
  b.push(1000, Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())));
  const auto q = b.at(250);
  ASSERT_TRUE(q);
  EXPECT_NEAR(heading_of(q->toRotationMatrix()), 0.05, 1e-12);
}

TEST(KStrongest, CraftedAzimuth) {
  PolarScan s;
  s.num_bins = 300;
  s.range_resolution_m = 0.5;
  s.azimuth_t_us = {100, 725};
  s.encoder = {0, 1400};
  s.azimuth_rad = {0.0, M_PI / 2};
  s.intensity.assign(600, 10);
  auto* r0 = s.row(0);
  r0[5] = 250;    // 2.5 m: inside r_min -> ignored
  r0[20] = 90;    // 10 m
  r0[40] = 200;   // 20 m
  r0[41] = 61;    // just above tau
  r0[60] = 60;    // not above tau (strict)
  r0[100] = 120;  // 50 m
  r0[250] = 255;  // 125 m: beyond r_max
  s.row(1)[30] = 100;
  KStrongestConfig cfg;
  cfg.k = 3;
  const auto pts = extract_k_strongest(s, cfg);
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_NEAR(pts[0].p.x(), 20.0, 1e-12);  // strongest first
  EXPECT_NEAR(pts[1].p.x(), 50.0, 1e-12);
  EXPECT_NEAR(pts[2].p.x(), 10.0, 1e-12);
  EXPECT_EQ(pts[0].t_us, 100);
  // Second azimuth at 90 deg: the point lies on +y, with that row's stamp.
  EXPECT_NEAR(pts[3].p.x(), 0.0, 1e-9);
  EXPECT_NEAR(pts[3].p.y(), 15.0, 1e-12);
  EXPECT_EQ(pts[3].t_us, 725);
  // Peaks-only keeps one return per local maximum: bin 41 (61) sits on the flank of bin 40.
  cfg.k = 10;
  cfg.peaks_only = true;
  const auto peaks = extract_k_strongest(s, cfg);
  for (const auto& p : peaks) EXPECT_GT(std::abs(p.p.x() - 20.5), 1e-9);
}

namespace {
// The definition, written plainly: every bin above tau_raw in range (local maxima only when
// asked), fully sorted by intensity, nearer bin first on ties, the first k kept.
std::vector<int> k_strongest_bins_by_full_sort(const PolarScan& s, std::size_t a,
                                               const KStrongestConfig& cfg) {
  const std::uint8_t* row = s.row(a);
  std::vector<std::pair<int, int>> cand;  // (-intensity, bin)
  for (int b = 0; b < s.num_bins; ++b) {
    const double r = b * s.range_resolution_m + s.range_offset_m;
    if (r < cfg.r_min_m - 1e-9 || r > cfg.r_max_m + 1e-9 || row[b] <= cfg.tau_raw) continue;
    if (cfg.peaks_only &&
        ((b > 0 && row[b - 1] > row[b]) || (b + 1 < s.num_bins && row[b + 1] >= row[b])))
      continue;
    cand.emplace_back(-int(row[b]), b);
  }
  std::sort(cand.begin(), cand.end());
  std::vector<int> bins;
  for (std::size_t i = 0; i < cand.size() && i < std::size_t(cfg.k); ++i)
    bins.push_back(cand[i].second);
  return bins;
}
}  // namespace

TEST(KStrongest, BlockSkippingGivesExactlyTheFullSortsTopK) {
  // Rows like a radar's (low noise, a few bright returns, plateaus of equal intensity that test
  // the tie rule) and rows of pure bright noise where almost no block can be skipped.
  std::mt19937 rng(11);
  PolarScan s;
  s.num_bins = 1000;
  s.range_resolution_m = 0.1;
  const int rows = 60;
  for (int a = 0; a < rows; ++a) {
    s.azimuth_t_us.push_back(1000 * a);
    s.encoder.push_back(a);
    s.azimuth_rad.push_back(0.1 * a);
  }
  s.intensity.resize(std::size_t(rows) * s.num_bins);
  std::uniform_int_distribution<int> noise(0, 70), bright(61, 255), any(0, 255), pos(0, 999);
  for (int a = 0; a < rows; ++a) {
    std::uint8_t* row = s.row(a);
    for (int b = 0; b < s.num_bins; ++b) row[b] = std::uint8_t(a % 3 == 2 ? any(rng) : noise(rng));
    for (int i = 0; i < 25; ++i) row[pos(rng)] = std::uint8_t(bright(rng));
    if (a % 3 == 1) std::fill(row + 300, row + 340, std::uint8_t(200));  // a plateau: ties
  }
  for (int k : {1, 4, 10, 37}) {
    for (bool peaks : {false, true}) {
      KStrongestConfig cfg;
      cfg.k = k;
      cfg.peaks_only = peaks;
      cfg.r_min_m = 5.04;
      cfg.r_max_m = 93.33;  // off the bin grid: no rounding question at the gates
      const auto pts = extract_k_strongest(s, cfg);
      std::size_t next = 0;
      for (int a = 0; a < rows; ++a) {
        const auto want = k_strongest_bins_by_full_sort(s, a, cfg);
        for (int b : want) {
          ASSERT_LT(next, pts.size());
          EXPECT_NEAR(pts[next].p.norm(), b * 0.1, 1e-9) << "k " << k << " row " << a;
          EXPECT_EQ(pts[next].intensity, float(s.row(a)[b]));
          ++next;
        }
      }
      EXPECT_EQ(next, pts.size()) << "k " << k << " peaks " << peaks;
    }
  }
}

TEST(TiltFilter, DisplacementOfAKnownPointUnderAKnownTilt) {
  // A 3 deg pitch about y lifts a point 50 m ahead by 50 sin(3 deg) = 2.62 m; a point on the
  // rotation axis does not move.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(deg2rad(3), Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(vertical_displacement_m({50, 0, 0}, R), 50 * std::sin(deg2rad(3)), 1e-12);
  EXPECT_NEAR(vertical_displacement_m({0, 50, 0}, R), 0.0, 1e-12);
  // Yaw does not change heights.
  const Eigen::Matrix3d Rz = rot_z(1.0) * R;
  EXPECT_NEAR(vertical_displacement_m({50, 0, 0}, Rz), vertical_displacement_m({50, 0, 0}, R),
              1e-12);
  // Cauchy weight and the hard threshold: with gamma 3.5 and tau 0.8 the cut is at 1.75 m.
  EXPECT_NEAR(cauchy_weight(1.75, 3.5), 0.8, 1e-12);
  TiltFilterConfig cfg;
  std::vector<RadarPoint> pts = {{{20, 0, 0}, 0, 1}, {{40, 0, 0}, 0, 1}, {{0, 90, 0}, 0, 1}};
  // Off by default (method tiro-tilt-filter): every point kept with weight 1.
  const auto off = apply_tilt_filter(pts, R, cfg);
  ASSERT_EQ(off.points.size(), 3u);
  EXPECT_EQ(off.weights[1], 1.0);
  cfg.enabled = true;
  const auto out = apply_tilt_filter(pts, R, cfg);
  ASSERT_EQ(out.points.size(), 2u);  // 40 m ahead rises 2.09 m > 1.75 m: dropped
  EXPECT_NEAR(out.weights[0], cauchy_weight(20 * std::sin(deg2rad(3)), 3.5), 1e-12);
  EXPECT_EQ(out.points[1].p.y(), 90);
  // Hard threshold only: the same points survive, each with weight 1.
  cfg.cauchy_weights = false;
  const auto hard = apply_tilt_filter(pts, R, cfg);
  ASSERT_EQ(hard.points.size(), 2u);
  EXPECT_EQ(hard.weights[0], 1.0);
  EXPECT_EQ(hard.weights[1], 1.0);
}

TEST(Icp2D, RecoversAKnownTransformDespiteOutliers) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-40, 40);
  std::normal_distribution<double> N(0, 0.03);
  std::vector<Eigen::Vector2d> target;
  // Structured scene: walls and posts.
  for (double t = -30; t <= 30; t += 0.1) {
    target.emplace_back(t, 25);
    target.emplace_back(-28, t);
    target.emplace_back(t * 0.7 + 5, -20 + 0.3 * t);
  }
  for (int i = 0; i < 30; ++i) target.emplace_back(U(rng) * 0.5, U(rng) * 0.5);  // posts
  Eigen::Isometry2d T_true = Eigen::Isometry2d::Identity();
  T_true.linear() = Eigen::Rotation2Dd(deg2rad(2.5)).toRotationMatrix();
  T_true.translation() << 0.6, -0.35;
  std::vector<Eigen::Vector2d> source;
  for (const auto& p : target)
    source.push_back(T_true.inverse() * p + Eigen::Vector2d(N(rng), N(rng)));
  PointIndex2D index(target);
  IcpConfig cfg;
  for (int i = 0; i < 40; ++i) source.emplace_back(U(rng), U(rng));  // outliers
  std::vector<double> w(source.size(), 1.0);
  cfg.prior_term = false;  // the default knn (4) and Cauchy kernel, no pull towards the guess
  const auto r = register_icp_2d(source, w, index, Eigen::Isometry2d::Identity(), cfg);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_NEAR(r.T_target_source.translation().x(), 0.6, 0.02);
  EXPECT_NEAR(r.T_target_source.translation().y(), -0.35, 0.02);
  EXPECT_NEAR(
      rad2deg(std::atan2(r.T_target_source.linear()(1, 0), r.T_target_source.linear()(0, 0))), 2.5,
      0.05);
  // A correction beyond the divergence bound is reported as a failure, and the result is the
  // prior, never a half-converged pose presented as success.
  IcpConfig strict = cfg;
  strict.max_correction_m = 0.2;
  const auto f = register_icp_2d(source, w, index, Eigen::Isometry2d::Identity(), strict);
  EXPECT_FALSE(f.success);
  EXPECT_NE(f.failure.find("diverged"), std::string::npos);
  EXPECT_TRUE(f.T_target_source.isApprox(Eigen::Isometry2d::Identity()));
  // No overlap at all: too few correspondences.
  Eigen::Isometry2d far = Eigen::Isometry2d::Identity();
  far.translation() << 500, 500;
  const auto g = register_icp_2d(source, w, index, far, cfg);
  EXPECT_FALSE(g.success);
  EXPECT_NE(g.failure.find("too few correspondences"), std::string::npos);
}

TEST(Icp2D, ReusedCorrespondencesGiveTheSameResultAsFreshSearches) {
  // The neighbour cache must only skip searches whose answer it can prove: the pose, the
  // iteration count and the pair count equal those of a new KD-tree search every iteration.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-50, 50);
  std::normal_distribution<double> N(0, 0.05);
  std::vector<Eigen::Vector2d> target;
  for (int i = 0; i < 1200; ++i) target.emplace_back(U(rng), U(rng));
  const PointIndex2D index(target);
  for (double yaw_deg : {0.3, 1.5, 4.0}) {
    Eigen::Isometry2d T_true = Eigen::Isometry2d::Identity();
    T_true.linear() = Eigen::Rotation2Dd(deg2rad(yaw_deg)).toRotationMatrix();
    T_true.translation() << 0.4, -0.2;
    std::vector<Eigen::Vector2d> source;
    for (int i = 0; i < 500; ++i)
      source.push_back(T_true.inverse() * target[i] + Eigen::Vector2d(N(rng), N(rng)));
    std::vector<double> w(source.size(), 1.0);
    IcpConfig cfg;
    cfg.prior_term = false;
    const auto cached = register_icp_2d(source, w, index, Eigen::Isometry2d::Identity(), cfg);
    cfg.reuse_correspondences = false;
    const auto fresh = register_icp_2d(source, w, index, Eigen::Isometry2d::Identity(), cfg);
    ASSERT_TRUE(fresh.success) << fresh.failure;
    EXPECT_GT(fresh.iterations, 3);
    EXPECT_EQ(cached.iterations, fresh.iterations);
    EXPECT_EQ(cached.correspondences, fresh.correspondences);
    EXPECT_EQ(cached.T_target_source.matrix(), fresh.T_target_source.matrix()) << yaw_deg;
    EXPECT_EQ(cached.rmse_m, fresh.rmse_m);
  }
}

namespace {
// Mean x error of registering a scan at the origin against a map of the 30 scans before it
// (0.55 m apart along -x), over 10 random scenes: 150 posts seen by every scan plus speckle-
// like clutter in a 5-15 m ring around each scan (new random points every scan, like ground
// clutter). The map's clutter is densest behind the vehicle, where all earlier rings overlap.
double mean_x_error_with_trailing_clutter(const IcpConfig& cfg) {
  double sum = 0;
  const int trials = 10;
  for (int trial = 0; trial < trials; ++trial) {
    std::mt19937 rng(100 + trial);
    std::uniform_real_distribution<double> U(0, 1);
    std::normal_distribution<double> N(0, 0.05);
    std::vector<Eigen::Vector2d> posts;
    for (int i = 0; i < 150; ++i) {
      const double a = 2 * std::numbers::pi * U(rng), r = 8 + 30 * U(rng);
      posts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    const auto scan_world = [&](double x0, VoxelGrid2D& grid) {
      for (const auto& p : posts)
        for (int k = 0; k < 3; ++k) grid.add(p + Eigen::Vector2d(N(rng), N(rng)));
      for (int i = 0; i < 400; ++i) {
        const double a = 2 * std::numbers::pi * U(rng), r = 5 + 10 * U(rng);
        grid.add(Eigen::Vector2d(x0 + r * std::cos(a), r * std::sin(a)));
      }
    };
    VoxelGrid2D map(cfg.voxel_m), scan(cfg.voxel_m);
    for (int k = 30; k >= 1; --k) scan_world(-0.55 * k, map);
    scan_world(0.0, scan);
    const PointIndex2D index(map.centroids());
    const auto source = scan.centroids();
    const auto r = register_icp_2d(source, std::vector<double>(source.size(), 1.0), index,
                                   Eigen::Isometry2d::Identity(), cfg);
    EXPECT_TRUE(r.success) << r.failure;
    sum += r.T_target_source.translation().x();
  }
  return sum / trials;
}
}  // namespace

TEST(Icp2D, ClutterDenserBehindDoesNotShortenTheMotion) {
  // The truth is x = 0. Neighbours a voxel away inside the clutter pull each source point
  // toward the denser side; the default kernel keeps that under 3 % of a 0.55 m sweep (the
  // registration alone: no prior term to hold it at the guess).
  IcpConfig cfg;
  cfg.prior_term = false;
  EXPECT_LT(std::abs(mean_x_error_with_trailing_clutter(cfg)), 0.015);
  // The test sees the effect: a kernel twice as wide drags the scan backwards.
  cfg.kernel_scale_m = 0.5;
  EXPECT_LT(mean_x_error_with_trailing_clutter(cfg), -0.015);
}

TEST(SubmapStore, TiltProximityPicksTheLevelSubmapAndRejectsTheTiltedOne) {
  SubmapConfig cfg;
  SubmapStore store(cfg, 1.0);
  const std::vector<Eigen::Vector3d> pts = {{10, 0, 0}, {0, 10, 0}};
  Eigen::Isometry3d level = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tilted = Eigen::Isometry3d::Identity();
  tilted.translation() << 2, 0, 0;  // closer to the query below
  tilted.linear() = Eigen::AngleAxisd(deg2rad(6), Eigen::Vector3d::UnitY()).toRotationMatrix();
  const int a = store.insert(nullptr, level, pts);
  const int b = store.insert(nullptr, tilted, pts);
  EXPECT_NE(a, b);
  Eigen::Isometry3d query = Eigen::Isometry3d::Identity();
  query.translation() << 3, 0, 0;
  query.linear() = Eigen::AngleAxisd(deg2rad(1), Eigen::Vector3d::UnitX()).toRotationMatrix();
  Submap* s = store.lookup(query);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->id, a);  // the tilted one is nearer but 6 deg off
  EXPECT_EQ(store.lookup_fallback(query)->id, b);
  // Just beyond r_submap (the scan that leaves a submap) only the fallback finds one: the
  // nearest anchor, 21 m away.
  query.translation() << 23, 0, 0;
  query.linear().setIdentity();
  EXPECT_EQ(store.lookup(query), nullptr);
  ASSERT_NE(store.lookup_fallback(query), nullptr);
  EXPECT_EQ(store.lookup_fallback(query)->id, b);
  // Beyond the fallback radius nothing matches.
  query.translation() << 50, 0, 0;
  EXPECT_EQ(store.lookup(query), nullptr);
  EXPECT_EQ(store.lookup_fallback(query), nullptr);
  // Memory bound: never more than max_submaps.
  SubmapConfig small;
  small.max_submaps = 3;
  SubmapStore bounded(small, 1.0);
  for (int i = 0; i < 10; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << 30.0 * i, 0, 0;
    bounded.insert(nullptr, T, pts);
  }
  EXPECT_EQ(bounded.size(), 3u);
}

TEST(SubmapStore, StickyKeepsThePreviousSubmapWhileItIsCompatible) {
  SubmapConfig cfg;
  SubmapStore store(cfg, 1.0);
  const std::vector<Eigen::Vector3d> pts = {{10, 0, 0}};
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B = Eigen::Isometry3d::Identity();
  B.translation() << 25, 0, 0;  // beyond r_submap of A: its own submap
  const int a = store.insert(nullptr, A, pts);
  const int b = store.insert(nullptr, B, pts);
  ASSERT_NE(a, b);
  Eigen::Isometry3d query = Eigen::Isometry3d::Identity();
  query.translation() << 15, 0, 0;  // within r_submap of both, closer to B
  EXPECT_EQ(store.lookup(query)->id, b);
  EXPECT_EQ(store.lookup(query, a)->id, a);  // the previous scan's submap is kept
  // ... but not once it is out of range or out of tilt.
  query.translation() << 21, 0, 0;
  EXPECT_EQ(store.lookup(query, a)->id, b);
  query.translation() << 15, 0, 0;
  query.linear() = Eigen::AngleAxisd(deg2rad(4), Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_EQ(store.lookup(query, a), nullptr);  // both are 4 deg off
  // The paper's literal reading: the closest compatible anchor every scan.
  SubmapConfig literal;
  literal.sticky = false;
  SubmapStore plain(literal, 1.0);
  plain.insert(nullptr, A, pts);
  const int b2 = plain.insert(nullptr, B, pts);
  query.linear().setIdentity();
  EXPECT_EQ(plain.lookup(query, 0)->id, b2);
}

TEST(SubmapStore, WhatTheScansOverAnImuGapInsertedIsUndoneOnlyWhenAnOlderSubmapIsNear) {
  SubmapConfig cfg;
  const std::vector<Eigen::Vector3d> pts = {{10, 0, 0}};
  const std::vector<Eigen::Vector3d> more = {{10, 0, 0}, {0, 10, 0}, {-10, 0, 0}};
  const auto pose = [](double x_m, double pitch_deg) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << x_m, 0, 0;
    T.linear() = Eigen::AngleAxisd(deg2rad(pitch_deg), Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
  };
  const auto build = [&](SubmapStore& store) {
    store.insert(nullptr, pose(0, 1), pts);
    store.insert(nullptr, pose(25, 20), pts);
    store.begin_checkpoint();
    Submap* ramp = store.lookup(pose(26, 20));
    EXPECT_EQ(store.insert(ramp, pose(26, 20), more), 1);  // extends the ramp's submap
    store.insert(nullptr, pose(33, 15), pts);              // starts new ones
    store.insert(nullptr, pose(34, 18), pts);
  };
  SubmapStore store(cfg, 1.0);
  build(store);
  ASSERT_EQ(store.size(), 4u);
  // The heading reference after a tilt reset: the submap nearest the scan's tilt within the
  // fallback radius, although others at another tilt are nearer (35 m against 1-10 m).
  const Eigen::Isometry3d query = pose(35, 0);
  EXPECT_EQ(store.lookup_nearest_tilt(query)->id, 0);
  EXPECT_TRUE(store.roll_back(query));
  ASSERT_EQ(store.size(), 2u);
  EXPECT_EQ(store.lookup_fallback(query)->id, 1);
  EXPECT_EQ(store.lookup_fallback(query)->search_index().points().size(), 1u);  // as it was
  EXPECT_EQ(store.lookup_fallback(query)->scans, 1);
  EXPECT_EQ(store.insert(nullptr, query, pts), 4);  // ids are not reused
  // Far from every older submap nothing is undone: the run would have nothing to register to.
  SubmapStore far(cfg, 1.0);
  build(far);
  EXPECT_FALSE(far.roll_back(pose(70, 0)));
  EXPECT_EQ(far.size(), 4u);
  EXPECT_FALSE(far.checkpoint_open());
  // Without a reset the checkpoint is closed and everything stays.
  SubmapStore kept(cfg, 1.0);
  build(kept);
  kept.end_checkpoint();
  EXPECT_FALSE(kept.roll_back(query));
  EXPECT_EQ(kept.size(), 4u);
}

TEST(Deskew, TranslationLetsTheRegistrationRecoverThePoseAtTheSweepStart) {
  // A radar at 5 m/s sweeps 200 fixed scatterers once in 0.25 s, starting at the map origin.
  // Each scatterer is stamped when the beam passes it. Registered against the scatterers
  // themselves, the sweep must come out at the origin: the pose is stamped at the sweep start.
  const double v_m_s = 5.0, sweep_s = 0.25;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::Vector2d> world;
  while (world.size() < 200) {
    const Eigen::Vector2d q(50 * U(rng), 50 * U(rng));
    if (q.norm() > 10) world.push_back(q);
  }
  std::vector<RadarPoint> sweep;
  for (const auto& q : world) {
    double t_s = 0;  // the time at which the beam's azimuth reaches q, seen from where it is then
    for (int it = 0; it < 5; ++it) {
      const Eigen::Vector2d rel = q - Eigen::Vector2d(v_m_s * t_s, 0);
      double az = std::atan2(rel.y(), rel.x());
      if (az < 0) az += 2 * std::numbers::pi;
      t_s = sweep_s * az / (2 * std::numbers::pi);
    }
    const Eigen::Vector2d rel = q - Eigen::Vector2d(v_m_s * t_s, 0);
    sweep.push_back({Eigen::Vector3d(rel.x(), rel.y(), 0), std::llround(t_s * 1e6), 1});
  }
  auto R_id = [](std::int64_t) { return Eigen::Matrix3d::Identity().eval(); };
  PointIndex2D index(world);
  IcpConfig cfg;
  cfg.prior_term = false;
  cfg.knn = 1;
  Eigen::Isometry2d guess = Eigen::Isometry2d::Identity();
  guess.translation() << 0.3, -0.2;
  auto registered_offset_m = [&](bool translation) {
    DeskewConfig dc;
    dc.translation = translation;
    const auto pts = deskew_points(sweep, R_id, Eigen::Vector3d(v_m_s, 0, 0), dc);
    std::vector<Eigen::Vector2d> source;
    for (const auto& p : pts) source.push_back(p.p.head<2>());
    const auto r =
        register_icp_2d(source, std::vector<double>(source.size(), 1.0), index, guess, cfg);
    EXPECT_TRUE(r.success) << r.failure;
    return r.T_target_source.translation().norm();
  };
  EXPECT_LT(registered_offset_m(true), 0.01);
  // Rotation-only deskew leaves the sweep sheared by up to v * T = 1.25 m; the registration
  // lands about half of that behind the sweep start.
  EXPECT_GT(registered_offset_m(false), 0.3);
}

TEST(Deskew, UndoesAKnownRotationDuringASweep) {
  // The sensor yaws at 0.8 rad/s; a wall point fixed in the world is observed at 4 azimuth
  // times. After deskew all observations coincide in the frame of the earliest azimuth.
  const double rate = 0.8;
  auto R_world_radar = [&](std::int64_t t_us) { return rot_z(rate * t_us * 1e-6); };
  const Eigen::Vector3d p_world(20, 5, 0);
  std::vector<RadarPoint> pts;
  for (std::int64_t t : {1000LL, 60000LL, 130000LL, 249000LL})
    pts.push_back({R_world_radar(t).transpose() * p_world, t, 1});
  std::int64_t t0 = 0;
  const auto out = deskew_points(pts, R_world_radar, Eigen::Vector3d::Zero(), DeskewConfig{}, &t0);
  EXPECT_EQ(t0, 1000);
  const Eigen::Vector3d expect = R_world_radar(1000).transpose() * p_world;
  for (const auto& p : out) EXPECT_LT((p.p - expect).norm(), 1e-9);
  // Translation option: a sensor moving at 2 m/s along x.
  auto R_id = [](std::int64_t) { return Eigen::Matrix3d::Identity().eval(); };
  std::vector<RadarPoint> moving;
  for (std::int64_t t : {0LL, 125000LL, 250000LL})
    moving.push_back({p_world - Eigen::Vector3d(2.0 * t * 1e-6, 0, 0), t, 1});
  DeskewConfig both;
  both.translation = true;
  for (const auto& p : deskew_points(moving, R_id, Eigen::Vector3d(2, 0, 0), both))
    EXPECT_LT((p.p - p_world).norm(), 1e-9);
}
