// Simulator: physical consistency, geometry of returns, determinism, tilt and intensity statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "test_helpers.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/io/fomo_session.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/io/trajectory_io.hpp"
#include "tiro/sim/sim_config.hpp"

using namespace tiro;
using namespace tiro::sim;

namespace {

// Flat, empty world with an optional primitive; a vehicle that stands still with a given attitude.
World flat_world(double half_m = 150) {
  World w;
  const double cell = 0.5;
  const int n = int(2 * half_m / cell) + 1;
  w.terrain = Heightfield(-half_m, -half_m, cell, n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) w.terrain.material_at(i, j) = Material::kGravel;
  w.terrain.update_max();
  return w;
}

// The flat world with one concrete post (0.5 m radius, 6 m tall) standing at (x, y).
World world_with_post(double x, double y, double half_m = 200) {
  World w = flat_world(half_m);
  w.primitives.push_back(
      {Primitive::Kind::kCylinder, Material::kConcrete, {x, y, 0}, {0.5, 0, 6}, 0});
  w.finalise();
  return w;
}

GroundTruth standing(const Eigen::Matrix3d& R, double height_m) {
  GroundTruth gt;
  gt.rate_hz = 200;
  for (int k = 0; k < 200; ++k) {
    gt.t_s.push_back(k / 200.0);
    gt.position.emplace_back(0, 0, height_m);
    gt.orientation.emplace_back(R);
    gt.speed_m_s.push_back(0);
  }
  return gt;
}

RadarModelConfig quiet_radar() {
  RadarModelConfig r;
  r.speckle = false;
  r.noise_std_counts = 0.0;
  r.timestamp_jitter_us = 0;
  return r;
}

// Azimuth row closest to a given angle (radar frame).
std::size_t row_towards(const PolarScan& s, double az) {
  std::size_t best = 0;
  double bd = 1e9;
  for (std::size_t a = 0; a < s.num_azimuths(); ++a) {
    const double d = std::abs(wrap_angle(s.azimuth_rad[a] - az));
    if (d < bd) bd = d, best = a;
  }
  return best;
}

int argmax_bin(const PolarScan& s, std::size_t row, int from_bin) {
  const auto* r = s.row(row);
  return int(std::max_element(r + from_bin, r + s.num_bins) - r);
}

// One radar-model option off and on: the scan at t_s rendered with `cfg`, then with `enable`
// applied to it, and the row of the first that points at p_world.
struct OnOffScans {
  PolarScan off, on;
  std::size_t row = 0;
};
template <typename Enable>
OnOffScans render_off_on(const World& w, const GroundTruth& gt, RadarModelConfig cfg, double t_s,
                         const Eigen::Vector3d& p_world, Enable enable) {
  const auto T_br = simulated_calibration().lookup("base_link", "navtech");
  OnOffScans s;
  s.off = RadarRenderer(w, cfg, 1).render(gt, T_br, t_s, 0, 0);
  enable(cfg);
  s.on = RadarRenderer(w, cfg, 1).render(gt, T_br, t_s, 0, 0);
  const Eigen::Vector3d p_r = (gt.at(t_s) * T_br).inverse() * p_world;
  s.row = row_towards(s.off, std::atan2(p_r.y(), p_r.x()));
  return s;
}

}  // namespace

TEST(SimImu, NoiseFreeGyroAndAccelIntegrateToTheGroundTruth) {
  auto cfg = make_simulator_config("quarry", "summer", 2);
  cfg.imu.enabled = false;
  cfg.max_duration_s = 90;  // through the downhill and the ditch
  Simulator s(cfg);
  const auto& gt = s.truth();
  const auto T_bi = s.calibration().lookup("base_link", "vectornav");
  const auto imu = s.imu();
  ASSERT_EQ(imu.size(), gt.t_s.size());
  const double dt = 1.0 / gt.rate_hz;
  auto R_imu = [&](std::size_t k) {
    return Eigen::Matrix3d(gt.orientation[k].toRotationMatrix() * T_bi.linear());
  };
  auto p_imu = [&](std::size_t k) {
    return Eigen::Vector3d(gt.position[k] +
                           gt.orientation[k].toRotationMatrix() * T_bi.translation());
  };
  Eigen::Quaterniond q(R_imu(0));
  Eigen::Vector3d v = (p_imu(1) - p_imu(0)) / dt;
  double worst_deg = 0, worst_v = 0;
  for (std::size_t k = 1; k + 1 < imu.size(); ++k) {
    const Eigen::Vector3d w = imu[k].gyro_rad_s;
    if (w.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    worst_deg = std::max(worst_deg, rad2deg(q.angularDistance(Eigen::Quaterniond(R_imu(k)))));
    // Velocity over [t_k, t_k+1] from the specific force at t_k (gravity removed).
    v += (R_imu(k) * imu[k].accel_m_s2 - Eigen::Vector3d(0, 0, kGravity_m_s2)) * dt;
    worst_v = std::max(worst_v, (v - (p_imu(k + 1) - p_imu(k)) / dt).norm());
  }
  std::printf("worst orientation error %.2e deg, worst velocity error %.2e m/s over %.0f s\n",
              worst_deg, worst_v, gt.duration_s());
  EXPECT_LT(worst_deg, 1e-3);
  EXPECT_LT(worst_v, 1e-6);
  // At rest the accelerometer reads +g along the world vertical.
  EXPECT_NEAR((R_imu(10) * imu[10].accel_m_s2).z(), kGravity_m_s2, 1e-9);
}

TEST(SimRadar, KnownReflectorAppearsAtTheRightRangeAndAzimuth) {
  // A concrete post 40 m ahead and 30 m to the left of base_link.
  const World w = world_with_post(40, 30, 150);
  const auto calib = simulated_calibration();
  const auto T_br = calib.lookup("base_link", "navtech");
  const GroundTruth gt = standing(Eigen::Matrix3d::Identity(), 1.114);
  RadarRenderer radar(w, quiet_radar(), 1);
  const PolarScan scan = radar.render(gt, T_br, 0.1, 0, 0);
  // Expected in the radar frame.
  const Eigen::Vector3d p_r = (gt.at(0.1) * T_br).inverse() * Eigen::Vector3d(40, 30, 2);
  const double az = std::atan2(p_r.y(), p_r.x());
  const double range = std::hypot(p_r.x(), p_r.y()) - 0.5;  // front face of the post
  const std::size_t row = row_towards(scan, az);
  const int bin = argmax_bin(scan, row, int(5 / scan.range_resolution_m));
  EXPECT_NEAR(bin * scan.range_resolution_m, range, 0.15);
  EXPECT_GT(scan.row(row)[bin], 100);
  // Ninety degrees away there is nothing but noise at that range.
  const std::size_t other = row_towards(scan, az + M_PI / 2);
  EXPECT_LT(scan.row(other)[bin], 50);
}

TEST(SimRadar, PitchedDownVehicleSeesTheGroundWhereGeometryPredicts) {
  World w = flat_world();
  w.finalise();
  const auto T_br = simulated_calibration().lookup("base_link", "navtech");
  const double pitch = deg2rad(6);  // nose down
  const GroundTruth down = standing(from_roll_pitch_yaw(0, pitch, 0), 1.114);
  RadarRenderer radar(w, quiet_radar(), 1);
  const PolarScan scan = radar.render(down, T_br, 0.1, 0, 0);
  const Eigen::Isometry3d T_wr = down.at(0.1) * T_br;
  const double h = T_wr.translation().z();
  // Forward: the beam centre meets the ground at h / sin(pitch). (FoMo's radar is mounted
  // through a yaw-180 frame, so base_link forward is not the radar's +x.)
  const double expect = h / std::sin(pitch);
  const Eigen::Vector3d fwd_r = T_br.linear().transpose() * Eigen::Vector3d::UnitX();
  const double az_fwd = std::atan2(fwd_r.y(), fwd_r.x());
  const std::size_t row = row_towards(scan, az_fwd);
  const int bin = argmax_bin(scan, row, int(5 / scan.range_resolution_m));
  std::printf("ground return ahead at %.2f m, geometry predicts %.2f m\n",
              bin * scan.range_resolution_m, expect);
  EXPECT_NEAR(bin * scan.range_resolution_m, expect, 0.25 * expect);
  EXPECT_GT(scan.row(row)[bin], 60);
  // Behind, the beam points up: no ground return.
  const std::size_t back = row_towards(scan, az_fwd + M_PI);
  EXPECT_LT(*std::max_element(scan.row(back) + int(5 / scan.range_resolution_m),
                              scan.row(back) + scan.num_bins),
            60);
  // Level, the ground is out of the main beam at short range.
  const GroundTruth level = standing(Eigen::Matrix3d::Identity(), 1.114);
  const PolarScan flat = radar.render(level, T_br, 0.1, 0, 0);
  EXPECT_LT(flat.row(row)[bin], scan.row(row)[bin]);
}

TEST(SimDeterminism, SameSeedSameOutputDifferentSeedDifferentOutput) {
  auto make = [](std::uint64_t seed) {
    auto c = make_simulator_config("quarry", "winter", seed);
    c.max_duration_s = 30;
    return std::make_unique<Simulator>(c);
  };
  auto a = make(5), b = make(5), c = make(6);
  const auto sa = a->scan(50), sb = b->scan(50), sc = c->scan(50);
  EXPECT_EQ(sa.intensity, sb.intensity);
  EXPECT_EQ(sa.azimuth_t_us, sb.azimuth_t_us);
  EXPECT_EQ(sa.encoder, sb.encoder);
  EXPECT_NE(sa.intensity, sc.intensity);
  const auto ia = a->imu(), ib = b->imu();
  ASSERT_EQ(ia.size(), ib.size());
  for (std::size_t k = 0; k < ia.size(); k += 97) EXPECT_EQ(ia[k].gyro_rad_s, ib[k].gyro_rad_s);
  // Encoder start offsets vary from scan to scan (FoMo: 7 in one scan, 5 in another).
  std::set<int> offsets;
  for (std::size_t i = 40; i < 60; ++i) offsets.insert(a->scan(i).encoder[0]);
  EXPECT_GT(offsets.size(), 3u);
}

// A run cut by distance ends where the vehicle has driven that far, whatever its speed, and the
// cut is the same as cutting the full run at that time.
TEST(SimDuration, MaxDistanceCutsTheRunWhereTheVehicleHasDrivenThatFar) {
  auto c = make_simulator_config("red", "summer", 2);
  c.max_duration_s = 60;
  const Simulator by_time(c);
  c.max_distance_m = 40;
  const Simulator by_distance(c);
  const auto& gt = by_distance.truth();
  double driven_m = 0;
  for (std::size_t k = 1; k < gt.t_s.size(); ++k)
    driven_m += (gt.position[k] - gt.position[k - 1]).head<2>().norm();
  EXPECT_GE(driven_m, 40.0);
  EXPECT_LT(driven_m, 40.1);  // one 200 Hz step at most past the mark
  ASSERT_LT(gt.duration_s(), by_time.truth().duration_s());
  EXPECT_LT(by_distance.num_scans(), by_time.num_scans());
  const double t_end = gt.duration_s();
  EXPECT_LT((gt.at(t_end).translation() - by_time.truth().at(t_end).translation()).norm(), 1e-9);
}

struct TiltStats {
  double max_pitch = 0, max_roll = 0, max_dpitch = 0, max_droll = 0;
};
TiltStats tilt_stats(const Simulator& s) {
  TiltStats t;
  Eigen::Vector3d prev;
  for (std::size_t i = 0; i < s.num_scans(); ++i) {
    const auto scan_t = s.scan_start_s(i);
    const Eigen::Vector3d rpy = roll_pitch_yaw(s.truth().at(scan_t).linear());
    t.max_pitch = std::max(t.max_pitch, rad2deg(std::abs(rpy.y())));
    t.max_roll = std::max(t.max_roll, rad2deg(std::abs(rpy.x())));
    if (i > 0) {
      t.max_dpitch = std::max(t.max_dpitch, rad2deg(std::abs(rpy.y() - prev.y())));
      t.max_droll = std::max(t.max_droll, rad2deg(std::abs(rpy.x() - prev.x())));
    }
    prev = rpy;
  }
  return t;
}

// The paper's real runs: |pitch| up to 30 deg and |roll| up to 8 deg, up to 13 deg of pitch and
// 4 deg of roll between consecutive scans. The simulated quarry must reach that, and not go far
// beyond it (it once rolled to 18 deg and pitched 22 deg between scans across the ditch).
TEST(SimTilt, QuarryAndOrangeReachThePapersDynamicsRedStaysFlat) {
  for (const char* name : {"quarry", "orange"})
    for (std::uint64_t seed : {1, 2}) {
      Simulator s(make_simulator_config(name, "winter", seed));
      const auto t = tilt_stats(s);
      std::printf("%s seed %llu: |pitch| %.1f |roll| %.1f, per-scan dpitch %.1f droll %.1f deg\n",
                  name, (unsigned long long)seed, t.max_pitch, t.max_roll, t.max_dpitch,
                  t.max_droll);
      EXPECT_GE(t.max_pitch, 25.0) << name;
      EXPECT_LE(t.max_pitch, 31.0) << name;
      EXPECT_GE(t.max_roll, 7.0) << name;
      EXPECT_LE(t.max_roll, 11.0) << name;
      EXPECT_GE(t.max_dpitch, 8.0) << name;
      EXPECT_LE(t.max_dpitch, 14.0) << name;
      EXPECT_GE(t.max_droll, 2.5) << name;
      EXPECT_LE(t.max_droll, 5.0) << name;
    }
  Simulator red(make_simulator_config("red", "summer", 1));
  const auto t = tilt_stats(red);
  EXPECT_LT(std::max(t.max_pitch, t.max_roll), 3.0);
  EXPECT_NEAR(red.path().length(), 300, 15);
}

TEST(SimRadar, IntensityStatisticsAreCloseToTheRealFomoScan) {
  TIRO_NEED_FIXTURE("fomo/red_2025-10-14-11-41/navtech/1760456485551626.png");
  struct Stats {
    double median_far, median_mid, frac60, peak;
  };
  auto stats = [](const std::vector<PolarScan>& scans) {
    std::vector<int> far, mid;
    long above = 0, total = 0;
    int peak = 0;
    for (const auto& s : scans)
      for (std::size_t a = 0; a < s.num_azimuths(); ++a)
        for (int b = 0; b < s.num_bins; ++b) {
          const double r = s.range_of_bin_m(b);
          const int v = s.row(a)[b];
          if (r >= 5 && r <= 100) {
            ++total;
            above += v > 60;
            peak = std::max(peak, v);
          }
          if (r >= 150 && r < 300) far.push_back(v);
          if (r >= 100 && r < 150) mid.push_back(v);
        }
    auto med = [](std::vector<int>& x) {
      std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
      return double(x[x.size() / 2]);
    };
    return Stats{med(far), med(mid), double(above) / total, double(peak)};
  };
  const auto real = stats({io::read_polar_png(
      test::fixture("fomo/red_2025-10-14-11-41/navtech/1760456485551626.png"), io::fomo_layout())});
  Simulator s(make_simulator_config("red", "summer", 1));
  std::vector<PolarScan> scans;
  for (std::size_t i = 60; i < s.num_scans(); i += 150) scans.push_back(s.scan(i));
  const auto sim = stats(scans);
  std::printf(
      "               real   sim\nmedian 150-300 %5.1f %5.1f\nmedian 100-150 %5.1f %5.1f\n"
      "frac>60 5-100  %5.3f %5.3f\npeak           %5.0f %5.0f\n",
      real.median_far, sim.median_far, real.median_mid, sim.median_mid, real.frac60, sim.frac60,
      real.peak, sim.peak);
  EXPECT_NEAR(sim.median_far, real.median_far, 3);  // noise floor far out
  EXPECT_NEAR(sim.median_mid, real.median_mid, 3);  // and how it falls with range
  EXPECT_GT(sim.frac60, 0.5 * real.frac60);         // share of strong bins in 5-100 m
  EXPECT_LT(sim.frac60, 2.0 * real.frac60);
  EXPECT_NEAR(sim.peak, real.peak, 25);  // peak levels
}

TEST(SimOutput, WritesAFomoSessionTheReadersAccept) {
  auto cfg = make_simulator_config("quarry", "summer", 1);
  cfg.max_duration_s = 12;
  Simulator s(cfg);
  const auto dir = test::temp_dir("sim_session");
  s.write_session(dir.string());
  io::FomoSessionReader r(dir.string());
  EXPECT_EQ(r.num_scans(), s.num_scans());
  const auto scan = r.read_scan(3);
  EXPECT_EQ(scan.num_azimuths(), 400u);
  EXPECT_EQ(scan.num_bins, 6848);
  EXPECT_EQ(scan.t_us, r.scan_stamp_us(3));
  EXPECT_EQ(r.read_imu().size(), s.imu().size());
  EXPECT_TRUE(r.has_ground_truth());
  EXPECT_TRUE(r.read_calibration()
                  .lookup("base_link", "navtech")
                  .isApprox(s.calibration().lookup("base_link", "navtech")));
  EXPECT_TRUE(std::filesystem::exists(dir / "gt_6dof.txt"));
}

TEST(SimRadar, MultipathGhostAppearsAtTwiceTheRangeOnlyWhenEnabled) {
  const World w = world_with_post(30, 20);
  const GroundTruth gt = standing(Eigen::Matrix3d::Identity(), 1.114);
  RadarModelConfig cfg = quiet_radar();
  cfg.simulated_range_m = 150;
  const auto s = render_off_on(w, gt, cfg, 0.1, Eigen::Vector3d(30, 20, 2),
                               [](RadarModelConfig& c) { c.multipath_ghost = true; });
  const PolarScan& plain = s.off;
  const PolarScan& ghosted = s.on;
  const std::size_t row = s.row;
  const int direct = argmax_bin(plain, row, int(5 / plain.range_resolution_m));
  const int ghost_from = int(1.5 * direct);
  const int ghost = argmax_bin(ghosted, row, ghost_from);
  EXPECT_NEAR(ghost, 2 * direct, 8);  // at twice the range (within the main lobe)
  EXPECT_GT(ghosted.row(row)[ghost], plain.row(row)[ghost] + 10);
  EXPECT_LT(ghosted.row(row)[ghost], ghosted.row(row)[direct]);  // weaker than the direct return
}

TEST(SimRadar, DopplerShiftMovesAnApproachedTargetCloserByBetaTimesSpeed) {
  const World w = world_with_post(60, 0);
  // Driving straight at the post at 10 m/s.
  GroundTruth gt;
  gt.rate_hz = 200;
  for (int k = 0; k < 200; ++k) {
    gt.t_s.push_back(k / 200.0);
    gt.position.emplace_back(10.0 * k / 200.0, 0, 1.114);
    gt.orientation.emplace_back(Eigen::Matrix3d::Identity());
    gt.speed_m_s.push_back(10);
  }
  const RadarModelConfig cfg = quiet_radar();
  const auto s = render_off_on(w, gt, cfg, 0.3, Eigen::Vector3d(60, 0, 2),
                               [](RadarModelConfig& c) { c.doppler_shift = true; });
  const PolarScan& still = s.off;
  const int b0 = argmax_bin(still, s.row, int(5 / still.range_resolution_m));
  const int b1 = argmax_bin(s.on, s.row, int(5 / still.range_resolution_m));
  EXPECT_NEAR((b0 - b1) * still.range_resolution_m, cfg.doppler_beta_s * 10.0, 0.1);
}

TEST(Simulator, StreamedScansEqualTheScansReadBackFromItsFiles) {
  // `tiro run --sim` and `tiro run FOLDER` on the same seed must see the same numbers: every
  // field of a streamed scan equals what the FoMo reader gives from the PNG the simulator writes.
  auto cfg = sim::make_simulator_config("quarry", "winter", 1, "");
  cfg.max_duration_s = 2;
  const sim::Simulator s(cfg);
  for (std::size_t i : {std::size_t(0), s.num_scans() - 1}) {
    const PolarScan streamed = s.scan(i);
    const PolarScan read =
        io::polar_scan_from_image(io::polar_scan_to_image(streamed), io::fomo_layout(), "sim");
    test::expect_same_scan(streamed, read);
  }
}

namespace {

// Speed statistics over arclength, as for a real ground truth: the speed over each 0.5 m of
// path (from the time spent on it), a 2.5 m moving average, samples above 0.3 m/s.
struct SpeedStats {
  double log_std = 0, corr_length_m = 0;
};
SpeedStats speed_stats(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& p) {
  std::vector<double> s{0}, t{t_s.front()};
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double d = (p[i] - p[i - 1]).head<2>().norm();
    if (d < 1e-9) continue;
    s.push_back(s.back() + d);
    t.push_back(t_s[i]);
  }
  const double step = 0.5;
  std::vector<double> v;
  std::size_t k = 0;
  double t_prev = t.front();
  for (double g = step; g < s.back(); g += step) {
    while (k + 2 < s.size() && s[k + 1] < g) ++k;
    const double f = (g - s[k]) / (s[k + 1] - s[k]);
    const double tg = t[k] + f * (t[k + 1] - t[k]);
    v.push_back(step / std::max(1e-3, tg - t_prev));
    t_prev = tg;
  }
  std::vector<double> lv;
  for (std::size_t i = 2; i + 2 < v.size(); ++i) {
    const double m = (v[i - 2] + v[i - 1] + v[i] + v[i + 1] + v[i + 2]) / 5;
    if (m > 0.3 && m < 6) lv.push_back(std::log(m));
  }
  double mean = 0, var = 0;
  for (double x : lv) mean += x / double(lv.size());
  for (double x : lv) var += (x - mean) * (x - mean) / double(lv.size());
  SpeedStats r;
  r.log_std = std::sqrt(var);
  for (std::size_t lag = 1; lag < lv.size() / 2; ++lag) {
    double c = 0;
    for (std::size_t i = 0; i + lag < lv.size(); ++i) c += (lv[i] - mean) * (lv[i + lag] - mean);
    if (c / double(lv.size() - lag) < var / std::exp(1.0)) {
      r.corr_length_m = double(lag) * step;
      break;
    }
  }
  return r;
}

}  // namespace

// The driver's speed wanders like a real driver's: FoMo's real red ground truth gives a
// log-speed std of 0.33 and a 1/e length of 14 m (two yellow runs: 0.43-0.44, 21-40 m). A fixed
// cruise speed gave 0.19 on the quarry, from starts, stops and turns alone.
TEST(SimVehicle, DriverSpeedVariesLikeTheRealFomoGroundTruth) {
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> sim_std, sim_len, fixed_std;
  for (const char* name : {"red", "quarry"})
    for (std::uint64_t seed : {1, 2, 3}) {
      auto cfg = make_simulator_config(name, "summer", seed);
      const Simulator s(cfg);
      const auto st = speed_stats(s.truth().t_s, s.truth().position);
      sim_std.push_back(st.log_std);
      sim_len.push_back(st.corr_length_m);
      cfg.scenario.speed_variation_sigma = 0;
      const Simulator fixed(cfg);
      fixed_std.push_back(speed_stats(fixed.truth().t_s, fixed.truth().position).log_std);
      std::printf("%s %llu: log-speed std %.2f (fixed cruise %.2f), 1/e length %.1f m\n", name,
                  (unsigned long long)seed, st.log_std, fixed_std.back(), st.corr_length_m);
    }
  EXPECT_GT(median(sim_std), 0.22);
  EXPECT_LT(median(sim_std), 0.5);
  EXPECT_GT(median(sim_len), 8.0);
  EXPECT_LT(median(sim_len), 45.0);
  EXPECT_LT(median(fixed_std), median(sim_std) - 0.05);

  const auto real_gt = test::find_fixture("fomo/red_2025-10-14-11-41/gt.txt");
  if (real_gt.empty()) return;  // the band above holds the fixture's numbers
  const auto real = io::read_trajectory(real_gt, io::TrajectoryFormat::kTum);
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (const auto& pose : real) {
    t.push_back(pose.t_s);
    p.push_back(pose.T_world_body.translation());
  }
  const auto st = speed_stats(t, p);
  std::printf("real red: log-speed std %.2f, 1/e length %.1f m\n", st.log_std, st.corr_length_m);
  EXPECT_NEAR(st.log_std, 0.33, 0.02);  // the statistic itself, on the real run
  EXPECT_NEAR(median(sim_std), st.log_std, 0.5 * st.log_std);
}
