// End to end: simulated quarry through the whole pipeline, determinism, configuration errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "test_helpers.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/core/odometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/io/text_table.hpp"
#include "tiro/io/trajectory_io.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

using namespace tiro;
namespace fs = std::filesystem;

using test::read_json;

TEST(EndToEnd, ShortQuarrySequenceStaysWithinAnRteBound) {
  // First 110 s of the quarry scenario: static start, approach, 26 deg downhill, the ditch and
  // the start of the climb with lateral slip. Streamed from the simulator (no disk).
  const auto dir = test::temp_dir("e2e_quarry");
  const auto r = test::run_tiro(
      "run --sim quarry --season winter --seed 11 --duration 110 --quiet --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(dir / "summary.json");
  std::printf("%s", r.output.c_str());
  for (const char* k : {"scans", "registration_failures", "median_ms_per_scan", "p99_ms_per_scan",
                        "decode_ms_median", "peak_rss_mb", "rte100_pct", "ape_rmse_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  const int scans = j["scans"].get<int>();
  EXPECT_GT(scans, 430);
  // ~130 m of path holds no 100 m FoMo segment after the first 100 m, so the bound is on the
  // KITTI-style overlapping segments (100 m) in the horizontal plane, and on the APE.
  EXPECT_LT(j["eval_2d"]["kitti_t_err_pct"].get<double>(), 10.0);
  EXPECT_LT(j["ape_rmse_2d_m"].get<double>(), 8.0);
  EXPECT_LT(j["registration_failures"].get<int>(), scans / 10);
  for (const char* f : {"trajectory.tum", "trajectory.kitti", "diagnostics.csv", "config.yaml"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_EQ(
      io::read_trajectory((dir / "trajectory.tum").string(), io::TrajectoryFormat::kTum).size(),
      std::size_t(scans));
  // The report: its figures, and the attitude behind the pitch/roll figure, which must follow
  // the ground truth down the 26 deg descent.
  for (const char* f : {"report.md", "trajectory.png", "side_view.png", "attitude.png"})
    EXPECT_GT(fs::exists(dir / f) ? fs::file_size(dir / f) : 0, 300u) << f;
  io::TableFormat csv;
  csv.columns = 12;
  csv.header = true;
  const auto rows = io::read_numeric_table((dir / "aligned.csv").string(), csv);
  std::vector<double> pitch_error;
  double steepest = 0;
  for (const auto& r : rows) {
    steepest = std::max(steepest, std::abs(r.values[11]));
    pitch_error.push_back(std::abs(r.values[9] - r.values[11]));
  }
  std::nth_element(pitch_error.begin(), pitch_error.begin() + pitch_error.size() / 2,
                   pitch_error.end());
  EXPECT_GT(steepest, 20.0);
  EXPECT_LT(pitch_error[pitch_error.size() / 2], 1.0) << "median |pitch error| (deg)";
}

TEST(EndToEnd, AccelerationCompensatedAttitudeKeepsHeightOnTheQuarryRamps) {
  // The first 110 s of a quarry run: a start from rest, the 26 deg downhill, the ditch. The
  // accelerometer feels the vehicle's own acceleration (the start, the turns); taken as gravity,
  // the attitude pitches and the lift turns that into height (9.8 m of 3-D APE on this seed).
  // The default attitude (imu.compensate_acceleration and imu.accel_lowpass_s) against the
  // paper's plain Madgwick: the 3-D APE must be far lower, the horizontal one no worse.
  const auto on = test::temp_dir("accel_on"), off = test::temp_dir("accel_off");
  const std::string sim = "run --sim quarry --season winter --seed 5 --duration 110 --quiet --out ";
  ASSERT_EQ(test::run_tiro(sim + on.string()).exit_code, 0);
  std::ofstream(off / "off.yaml")
      << "imu:\n  compensate_acceleration: false\n  accel_lowpass_s: 0\n";
  ASSERT_EQ(
      test::run_tiro(sim + off.string() + " --config " + (off / "off.yaml").string()).exit_code, 0);
  const auto j_on = read_json(on / "summary.json"), j_off = read_json(off / "summary.json");
  const double ape_on = j_on["ape_rmse_m"].get<double>(),
               ape_off = j_off["ape_rmse_m"].get<double>();
  std::printf("3-D APE %.2f m compensated, %.2f m plain; 2-D %.2f / %.2f m\n", ape_on, ape_off,
              j_on["ape_rmse_2d_m"].get<double>(), j_off["ape_rmse_2d_m"].get<double>());
  EXPECT_LT(ape_on, 0.5 * ape_off);
  EXPECT_LT(ape_on, 3.0);
  // Horizontally no worse beyond one run's noise: over seeds 5-8 the compensated 2-D APE is
  // 0.64/0.81/0.32/0.94 m against 0.49/1.07/0.66/1.03 m plain (compensated minus plain +0.15,
  // -0.26, -0.34, -0.09 m), so seed 5, the one seed where it is worse, is held to 0.2 m.
  EXPECT_LT(j_on["ape_rmse_2d_m"].get<double>(), j_off["ape_rmse_2d_m"].get<double>() + 0.2);
}

TEST(EndToEnd, SameInputGivesTheSameTrajectory) {
  const auto a = test::temp_dir("det_a"), b = test::temp_dir("det_b");
  for (const auto& d : {a, b})
    ASSERT_EQ(test::run_tiro("run --sim red --seed 4 --duration 40 --quiet --out " + d.string())
                  .exit_code,
              0);
  std::ifstream fa(a / "trajectory.tum"), fb(b / "trajectory.tum");
  const std::string sa((std::istreambuf_iterator<char>(fa)), {}),
      sb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_FALSE(sa.empty());
  EXPECT_EQ(sa, sb);
}

TEST(Config, UnknownKeysAndBadValuesAreRejectedByName) {
  const auto dir = test::temp_dir("cfg");
  const auto path = (dir / "c.yaml").string();
  std::ofstream(path) << "features:\n  k: 12\n  tau_raww: 60\nregistration:\n  knn: 4\n";
  OdometryConfig cfg;
  try {
    io::load_odometry_config(path, cfg);
    FAIL() << "accepted an unknown key";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("features.tau_raww"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("c.yaml"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "registration:\n  kernel: tukey\n";
  EXPECT_THROW(io::load_odometry_config(path, cfg), io::ConfigError);
  std::ofstream(path) << "features:\n  k: many\n";
  EXPECT_THROW(io::load_odometry_config(path, cfg), io::ConfigError);
  std::ofstream(path) << "tilt_filter:\n  tau_tilt: 1.5\n";
  EXPECT_THROW(io::load_odometry_config(path, cfg), io::ConfigError);
  // A valid file is applied, and the effective configuration round-trips.
  std::ofstream(path) << "features:\n  k: 12\nsubmaps:\n  on_no_submap: reset_velocity\n";
  OdometryConfig ok;
  io::load_odometry_config(path, ok);
  EXPECT_EQ(ok.features.k, 12);
  EXPECT_EQ(ok.on_no_submap, NoSubmapPolicy::kResetVelocity);
  std::ofstream(path) << io::odometry_config_yaml(ok);
  OdometryConfig again;
  io::load_odometry_config(path, again);
  EXPECT_EQ(io::odometry_config_yaml(again), io::odometry_config_yaml(ok));
  // The CLI names the key and exits non-zero.
  std::ofstream(path) << "registration:\n  voxel: 1.0\n";
  const auto r = test::run_tiro("run --sim red --duration 12 --quiet --config " + path + " --out " +
                                (dir / "o").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("registration.voxel"), std::string::npos) << r.output;
}

TEST(Config, ShippedDefaultsFileMatchesTheBuiltInDefaults) {
  OdometryConfig from_file;
  io::load_odometry_config(std::string(TIRO_SOURCE_DIR) + "/config/tiro.yaml", from_file);
  EXPECT_EQ(io::odometry_config_yaml(from_file),
            io::odometry_config_yaml(io::odometry_preset("tiro")));
}

TEST(Config, EachAblationChangesOnlyWhatItsNameSays) {
  // The YAML dump lists every option once; an ablation must differ from tiro in exactly the
  // lines its name promises (an option wired to the wrong field shows up here).
  auto lines = [](const std::string& method) {
    std::vector<std::string> out;
    std::istringstream in(io::odometry_config_yaml(io::odometry_preset(method)));
    std::string section, l;
    while (std::getline(in, l)) {
      if (!l.empty() && l[0] != ' ') section = l;
      out.push_back(section + "/" + l);
    }
    return out;
  };
  auto changed = [&](const std::string& method) {
    const auto base = lines("tiro"), other = lines(method);
    std::vector<std::string> diff;
    EXPECT_EQ(base.size(), other.size()) << method;
    for (std::size_t i = 0; i < std::min(base.size(), other.size()); ++i)
      if (base[i] != other[i]) diff.push_back(other[i]);
    return diff;
  };
  EXPECT_TRUE(io::odometry_preset("tiro").deskew.translation);
  EXPECT_EQ(changed("tiro-rotation-deskew"),
            std::vector<std::string>{"deskew:/  translation: false"});
  EXPECT_EQ(changed("tiro-no-deskew"), (std::vector<std::string>{"deskew:/  rotation: false",
                                                                 "deskew:/  translation: false"}));
  EXPECT_FALSE(io::odometry_preset("tiro").tilt_filter.enabled);
  EXPECT_EQ(changed("tiro-tilt-filter"), std::vector<std::string>{"tilt_filter:/  enabled: true"});
  EXPECT_EQ(changed("tiro-nearest-submap").size(), 1u);
  try {
    io::odometry_preset("tiro-trans-deskew");
    FAIL() << "accepted a method that no longer exists";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tiro-rotation-deskew"), std::string::npos) << e.what();
  }
}

TEST(EndToEnd, BadScanMidwayKeepsTheTrajectorySoFar) {
  const auto dir = test::temp_dir("midway");
  const auto session = dir / "session";
  ASSERT_EQ(test::run_tiro("sim --scenario red --duration 14 --quiet --out " + session.string())
                .exit_code,
            0);
  // Truncate the 50th scan.
  std::vector<fs::path> scans;
  for (const auto& e : fs::directory_iterator(session / "navtech")) scans.push_back(e.path());
  std::sort(scans.begin(), scans.end());
  ASSERT_GT(scans.size(), 50u);
  fs::resize_file(scans[50], fs::file_size(scans[50]) / 3);
  // By default the scan is skipped with a warning and the run goes on.
  const auto skip =
      test::run_tiro("run " + session.string() + " --quiet --out " + (dir / "skip").string());
  EXPECT_EQ(skip.exit_code, 0) << skip.output;
  EXPECT_NE(skip.output.find(scans[50].filename().string()), std::string::npos) << skip.output;
  const auto js = read_json(dir / "skip" / "summary.json");
  EXPECT_EQ(js["skipped_scans"].get<int>(), 1);
  EXPECT_EQ(js["scans"].get<std::size_t>(), scans.size() - 1);
  // --strict stops there, keeping the trajectory so far.
  const auto r = test::run_tiro("run " + session.string() + " --strict --quiet --out " +
                                (dir / "run").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(scans[50].filename().string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("truncated PNG"), std::string::npos) << r.output;
  EXPECT_EQ(
      io::read_trajectory((dir / "run" / "trajectory.tum").string(), io::TrajectoryFormat::kTum)
          .size(),
      50u);
  const auto j = read_json(dir / "run" / "summary.json");
  EXPECT_TRUE(j.contains("error"));
  // A missing IMU file is named.
  fs::remove(session / "vectornav.csv");
  const auto m =
      test::run_tiro("run " + session.string() + " --quiet --out " + (dir / "run2").string());
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.output.find("vectornav.csv"), std::string::npos) << m.output;
}

namespace {

// Heading (rad) of a rotation about the world z axis, for the yaw comparisons below.
double heading_rad(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// The first 130 s of tiro red summer seed 4 (flat streets, 186 deg of turns), tiro's config with
// its extrinsics, and the IMU's up axis: for the gyro-error tests.
struct RedStreets {
  static sim::SimulatorConfig config() {
    auto c = sim::make_simulator_config("red", "summer", 4);
    c.max_duration_s = 130;
    return c;
  }
  sim::Simulator sim{config()};
  OdometryConfig base = [this] {
    OdometryConfig c;
    io::set_extrinsics(c, sim.calibration());
    return c;
  }();
  Eigen::Vector3d up_imu = base.T_base_imu.linear().transpose() * Eigen::Vector3d::UnitZ();
};

// The truth at a pose's stamp.
Eigen::Isometry3d truth_at(const sim::Simulator& sim, const StampedPose& p) {
  return sim.truth_at_us(std::int64_t(std::llround(p.t_s * 1e6)));
}

// Heading error (deg) of pose p against the truth, both relative to the first of `poses`.
double heading_error_deg(const sim::Simulator& sim, const std::vector<StampedPose>& poses,
                         const StampedPose& p) {
  const auto truth = [&](const StampedPose& q) -> Eigen::Matrix3d {
    return truth_at(sim, q).linear();
  };
  const double est =
      heading_rad(poses.front().T_world_body.linear().transpose() * p.T_world_body.linear());
  const double gt = heading_rad(truth(poses.front()).transpose() * truth(p));
  return std::remainder(est - gt, 2 * std::numbers::pi) * 180 / std::numbers::pi;
}

}  // namespace

// Streams every scan of `sim` into `odom`, with the samples of `imu` up to the end of each
// sweep, and hands each result to `on_scan`. `keep_imu` drops the IMU samples it returns false
// for (an IMU gap).
void stream_scans(const sim::Simulator& sim, const std::vector<ImuSample>& imu, Odometry& odom,
                  const std::function<void(const ScanResult&)>& on_scan,
                  const std::function<bool(std::int64_t)>& keep_imu = {}) {
  std::size_t next = 0;
  for (std::size_t i = 0; i < sim.num_scans(); ++i) {
    const PolarScan scan = sim.scan(i);
    // As MethodRun feeds it: up to the sweep's end on the IMU's clock (imu.time_offset_ms).
    const std::size_t end = imu_feed_end(imu, next, scan, odom.imu_time_offset_us());
    for (; next < end; ++next)
      if (!keep_imu || keep_imu(imu[next].t_us)) odom.add_imu(imu[next]);
    on_scan(odom.add_scan(scan));
  }
}

// Streams every scan of `sim` (with the IMU up to the end of each sweep) into tiro configured by
// `cfg` plus the simulator's extrinsics, and hands each result to `on_scan`.
// `keep_imu` drops the IMU samples it returns false for (an IMU gap).
void stream_sim(const sim::Simulator& sim, OdometryConfig cfg,
                const std::function<void(const ScanResult&)>& on_scan,
                const std::function<bool(std::int64_t)>& keep_imu = {}) {
  io::set_extrinsics(cfg, sim.calibration());
  Odometry odom(cfg);
  stream_scans(sim, sim.imu(), odom, on_scan, keep_imu);
}

// The poses of `odom` over every scan of `sim`, fed the IMU samples `imu` (sim.imu() with an
// error added), once the IMU is ready.
std::vector<StampedPose> run_with_imu(const sim::Simulator& sim, const std::vector<ImuSample>& imu,
                                      Odometry& odom) {
  std::vector<StampedPose> poses;
  stream_scans(sim, imu, odom, [&](const ScanResult& r) {
    if (r.diag.status != ScanStatus::kImuNotReady) poses.push_back(r.pose);
  });
  return poses;
}

// The displacement from `from` to `to`, in `from`'s frame.
Eigen::Vector3d displacement_in(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  return from.linear().transpose() * (to.translation() - from.translation());
}

// Runs tiro (defaults plus `tweak`) over the first 80 s of tiro's quarry, winter, seed 2: the
// vehicle crests the 27 deg ramp at about 65 s, the pitch falling to 0 within a second. Returns
// the horizontal error of the displacement from the first pose to the last (each in its own first
// pose's frame) and counts the scans of the given kinds.
struct CrestRun {
  double displacement_error_m = 0;
  double tilt_error_rms_deg = 0, tilt_error_max_deg = 0;  ///< roll and pitch vs truth
  int fallbacks = 0, transitions = 0;
  double longest_transition_s = 0;  ///< first to last scan of the longest run of them
  /// Change of the height error (estimate against truth, both from the first pose) from 2 s
  /// before to 2 s after each point where the true |pitch| crosses 13 deg: a crest or a foot.
  std::vector<double> height_jumps_m;
  /// Mean horizontal error of the body's step from the previous scan (each in the previous body
  /// frame, estimate against truth) over the scans in a tilt transition.
  double transition_step_error_m = 0;
  /// The same over the scans whose translation leaned on the prior (young_submap_scans), and
  /// how many there were.
  double leaned_step_error_m = 0;
  int leaned = 0;
};
CrestRun run_quarry(unsigned seed, double duration_s,
                    const std::function<void(OdometryConfig&)>& tweak) {
  auto sim_cfg = sim::make_simulator_config("quarry", "winter", seed);
  sim_cfg.max_duration_s = duration_s;
  const sim::Simulator sim(sim_cfg);
  OdometryConfig cfg;
  tweak(cfg);
  std::vector<StampedPose> poses;
  std::vector<bool> in_transition, leaned;
  CrestRun run;
  double transition_from_s = -1;
  stream_sim(sim, cfg, [&](const ScanResult& r) {
    run.fallbacks += r.diag.status == ScanStatus::kRegisteredFallback;
    run.transitions += r.diag.tilt_transition;
    if (!r.diag.tilt_transition) {
      transition_from_s = -1;
    } else {
      if (transition_from_s < 0) transition_from_s = r.pose.t_s;
      run.longest_transition_s = std::max(run.longest_transition_s, r.pose.t_s - transition_from_s);
    }
    if (r.diag.status != ScanStatus::kImuNotReady) {
      poses.push_back(r.pose);
      in_transition.push_back(r.diag.tilt_transition);
      leaned.push_back(r.diag.young_submap_prior);
    }
  });
  const auto truth = [&](const StampedPose& p) { return truth_at(sim, p); };
  const auto& a = poses.front();
  const auto& b = poses.back();
  const Eigen::Vector3d d_gt = displacement_in(truth(a), truth(b));
  run.displacement_error_m =
      (displacement_in(a.T_world_body, b.T_world_body) - d_gt).head<2>().norm();
  double sum_sq = 0;
  for (const auto& p : poses) {
    // Roll and pitch do not depend on the yaw of either world frame.
    const Eigen::Vector2d d =
        (roll_pitch_yaw(p.T_world_body.linear()) - roll_pitch_yaw(truth(p).linear())).head<2>();
    const double e_deg = rad2deg(d.norm());
    sum_sq += e_deg * e_deg;
    run.tilt_error_max_deg = std::max(run.tilt_error_max_deg, e_deg);
  }
  run.tilt_error_rms_deg = std::sqrt(sum_sq / double(poses.size()));
  // Mean horizontal error of the body's step over the scans `selected` marks (each after the
  // first pose), and how many those were.
  const auto mean_step_error_m = [&](const std::vector<bool>& selected, int* count = nullptr) {
    double sum_m = 0;
    int n = 0;
    for (std::size_t k = 1; k < poses.size(); ++k) {
      if (!selected[k]) continue;
      const Eigen::Vector3d e = displacement_in(poses[k - 1].T_world_body, poses[k].T_world_body) -
                                displacement_in(truth(poses[k - 1]), truth(poses[k]));
      sum_m += e.head<2>().norm();
      ++n;
    }
    if (count) *count = n;
    return n > 0 ? sum_m / n : 0.0;
  };
  run.transition_step_error_m = mean_step_error_m(in_transition);
  run.leaned_step_error_m = mean_step_error_m(leaned, &run.leaned);
  const auto height_error_m = [&](double t_s) {
    const auto& p =
        *std::min_element(poses.begin(), poses.end(), [&](const auto& l, const auto& r) {
          return std::abs(l.t_s - t_s) < std::abs(r.t_s - t_s);
        });
    return (p.T_world_body.translation().z() - a.T_world_body.translation().z()) -
           (truth(p).translation().z() - truth(a).translation().z());
  };
  const auto steep = [&](const StampedPose& p) {
    return std::abs(roll_pitch_yaw(truth(p).linear()).y()) > deg2rad(13.0);
  };
  double last_crossing_s = -1e9;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const double t_s = poses[k].t_s;
    if (steep(poses[k]) == steep(poses[k - 1]) || t_s - last_crossing_s < 4.0 ||
        t_s + 2.0 > poses.back().t_s)
      continue;
    last_crossing_s = t_s;
    run.height_jumps_m.push_back(height_error_m(t_s + 2.0) - height_error_m(t_s - 2.0));
  }
  std::printf(
      "%.0f m driven, displacement error %.2f m, %d fallback scans, %d in transition, "
      "longest %.2f s (step error %.3f m), tilt error %.2f deg rms, %.2f deg max\n",
      d_gt.head<2>().norm(), run.displacement_error_m, run.fallbacks, run.transitions,
      run.longest_transition_s, run.transition_step_error_m, run.tilt_error_rms_deg,
      run.tilt_error_max_deg);
  return run;
}

CrestRun run_over_the_crest(const std::function<void(OdometryConfig&)>& tweak) {
  return run_quarry(2, 80, tweak);
}

// The transition guard as measured (3 deg over 1 s), with its longest carry and its lookback.
// The fit is the vehicle-frame one these tests were written for (session 19).
std::function<void(OdometryConfig&)> transition_guard(
    double max_s, double lookback_s, TransitionFitFrame frame = TransitionFitFrame::kVehicle) {
  return [max_s, lookback_s, frame](OdometryConfig& c) {
    c.imu.transition_tilt_deg = 3;
    c.imu.transition_window_s = 1.0;
    c.imu.transition_max_s = max_s;
    c.imu.transition_lookback_s = lookback_s;
    c.imu.transition_fit_frame = frame;
  };
}

// The defaults before session 36: no transition guard, the radar's velocity carried. Tests of
// mechanisms the guard would hide (it carries the translation through the ramps they act on)
// measure them so, as they were measured.
void without_transition_guard(OdometryConfig& c) {
  c.imu.transition_tilt_deg = 0;
  c.imu.velocity_at_imu = false;
}

TEST(FallbackPriorTranslation, BridgesTheStallAtTheCrestOfARamp) {
  // No submap is within theta_tilt at the crest, so the scans register to the nearest one at
  // another tilt, and their points (all where the tilted beam meets the terrain, which moves with
  // the vehicle) say it hardly moved. With submaps.fallback_prior_translation those scans take the
  // prior's translation instead. Measured, with the transition guard off: the displacement
  // error at 80 s falls from 1.56 m to 0.71 m (1.71 m to 0.25 m with session 11's Madgwick gain
  // of 0.01, 2.06 m to 0.61 m while the tilt filter was on by default). Both runs take the
  // paper's velocity prior, so that the option is measured alone: 1.44 m -> 0.29 m since the
  // tilt aid is on by default. With the default velocity filter (imu.velocity_gain 0.3) the
  // crest costs 0.74 m without the option and 0.47 m with it. And with the yaw prior at the
  // gyro's white noise (0.005 deg per sweep, the default before session 25): with the default
  // 0.02 the option no longer helps here (0.70 m without it, 0.89 m with it): the fallback
  // scans' headings, from points that move with the vehicle, now count.
  const auto no_guard = [](OdometryConfig& c) {
    c.imu.transition_tilt_deg = 0;
    c.imu.velocity_gain = 1;
    c.icp.prior_sigma_yaw_deg = 0.005;
  };
  const auto off = run_over_the_crest(no_guard);
  const auto on = run_over_the_crest([&](OdometryConfig& c) {
    no_guard(c);
    c.submaps.fallback_prior_translation = true;
  });
  EXPECT_GT(off.fallbacks, 5);
  EXPECT_EQ(off.transitions, 0);
  EXPECT_LT(on.displacement_error_m, 0.7 * off.displacement_error_m);
}

TEST(YoungSubmaps, LeanOnThePriorThroughTheQuarrysRamps) {
  // Where the tilt passes theta_tilt a new submap starts, and the scan after it registers
  // against that one scan, whose points are mostly where the tilted beam meets the terrain (they
  // move with the vehicle). With submaps.young_submap_scans 1 (off by default) those
  // registrations take a tight translation prior. tiro's quarry winter s3, first 140 s (the 28
  // deg ramp down, then the rolling pit floor at 8-14 deg): the displacement error at the end is
  // 0.79 m with it and 1.89 m without (0.86 m before the check of young_submap_check_s).
  const auto off = run_quarry(3, 140, without_transition_guard);
  const auto on = run_quarry(3, 140, [](OdometryConfig& c) {
    without_transition_guard(c);
    c.submaps.young_submap_scans = 1;
  });
  EXPECT_LT(on.displacement_error_m, 0.7 * off.displacement_error_m);
}

TEST(Height, CrossesTheCrestAndTheFootOfARampWithoutAJump) {
  // The height of each scan is set so that the body's displacement lies in its chassis plane.
  // The body origin (base_link, above the wheels) moves so; the radar, 0.92 m from it along
  // FoMo's vehicle, swings out of that plane by 0.92 m x the pitch change, 0.4 m over the 26 deg
  // crest. Before the body origin was used, each crest and foot put a jump of that size into the
  // height (seed 2, first 80 s: -0.62, +0.74 and -0.25 m; now -0.20, +0.34 and -0.21 m), and
  // FoMo's Kabsch alignment on the first quarter of a run tilts the whole run by it.
  const auto run = run_over_the_crest([](OdometryConfig&) {});
  ASSERT_GE(run.height_jumps_m.size(), 2u);
  double worst_m = 0, sum_m = 0;
  for (double j : run.height_jumps_m) {
    std::printf("height error change over a crest or foot: %+.2f m\n", j);
    worst_m = std::max(worst_m, std::abs(j));
    sum_m += std::abs(j);
  }
  EXPECT_LT(worst_m, 0.45);
  EXPECT_LT(sum_m / double(run.height_jumps_m.size()), 0.3);
}

TEST(TiltTransition, CarriesTheVelocityOverTheCrestOfARamp) {
  // imu.transition_tilt_deg: while the up axis turns by more than 3 deg per second, the
  // translation comes from the prior and the accelerometer carries the velocity measured before
  // the tilt began to change. Unlike the fallback option it starts with the tilt change, before
  // the registrations that lead into the crest have already slowed the prior down. Measured:
  // 1.56 m -> 0.37 m (1.71 m -> 0.67 m with session 11's Madgwick gain of 0.01; 1.44 m -> 0.47 m
  // since the tilt aid is on by default). Both runs take the paper's prior outside transitions,
  // so that the guard is measured alone: the default's velocity filter (imu.velocity_gain 0.3)
  // already keeps much of the speed over this crest (0.74 m without the guard, 0.60 m with it).
  const auto off = run_over_the_crest([](OdometryConfig& c) {
    c.imu.transition_tilt_deg = 0;
    c.imu.velocity_gain = 1;
  });
  const auto on = run_over_the_crest([](OdometryConfig& c) {
    c.imu.velocity_gain = 1;
    c.imu.transition_tilt_deg = 3;
    c.imu.transition_window_s = 1.0;
  });
  EXPECT_EQ(off.transitions, 0);
  EXPECT_GT(on.transitions, 3);
  EXPECT_LT(on.displacement_error_m, 0.7 * off.displacement_error_m);
}

TEST(VelocityFilter, CarriesTheImusVelocityWhenAskedAndTheLeanedStepsFollowIt) {
  // imu.velocity_at_imu: the accelerometer's velocity changes are the IMU's. Added to the
  // radar's velocity (the default), they miss the radar's swing about the IMU wherever the
  // pitch changes (on tiro's vehicle the radar is 1.3 m from the IMU). The scans that lean on
  // the prior (young_submap_scans 1) show the prior itself: their steps against the truth's.
  const auto tweak = [](bool at_imu) {
    return [at_imu](OdometryConfig& c) {
      c.submaps.young_submap_scans = 1;
      c.imu.velocity_at_imu = at_imu;
    };
  };
  const auto radar = run_quarry(3, 140, tweak(false));
  const auto imu = run_quarry(3, 140, tweak(true));
  std::printf(
      "scans leaned on the prior: %d, step error %.4f m (radar's velocity); %d, %.4f m "
      "(the IMU's)\n",
      radar.leaned, radar.leaned_step_error_m, imu.leaned, imu.leaned_step_error_m);
  ASSERT_GT(radar.leaned, 20);
  ASSERT_GT(imu.leaned, 20);
  EXPECT_LT(imu.leaned_step_error_m, radar.leaned_step_error_m);
}

TEST(TiltTransition, RestartVelocityFromAFitOfThePositionsOnARollingFloor) {
  // imu.transition_lookback_s: on tiro's rolling quarry floor (winter s4) transitions follow each
  // other every 1-2 s, and the scan pairs left between them for the 1.5 s mean were few and
  // isolated: at 79.5 s the guard restarted from 0.24 m/s against 1.15 m/s true and carried it
  // for 2.25 s (2.3 m lost; KITTI 2-D 3.22 % over the run, 0.59 % without the guard). The fit of
  // the registered positions over 3 s, in the vehicle's frame, restarts within a few tenths.
  // Measured over the first 86 s: 1.87 m of displacement error with the pair mean, 0.82 m with
  // the fit. (Over the crest above the fit is the worse, 1.60 against 0.37 m: the vehicle speeds
  // up there, and a 3 s fit lags; docs/benchmark.md, session 19.)
  const auto pairs = run_quarry(4, 86, transition_guard(2.5, 0));
  const auto fitted = run_quarry(4, 86, transition_guard(2.5, 3));
  std::printf("displacement error over 86 s: %.2f m with the pair mean, %.2f m with the fit\n",
              pairs.displacement_error_m, fitted.displacement_error_m);
  EXPECT_GT(fitted.transitions, 10);
  EXPECT_LT(fitted.displacement_error_m, 0.5 * pairs.displacement_error_m);
}

TEST(TiltTransition, RestartFromAWorldFrameFitFollowsTheSpeedUpOverTheCrest) {
  // imu.transition_fit_frame world: the fit lets the velocity change by what the accelerometer
  // measured over the lookback, so it returns the speed at the lookback's end. The vehicle-frame
  // fit holds one velocity over the lookback and returns its mean, so over the crest, where the
  // vehicle speeds up, it restarts slow (the test above). Measured over 80 s: 1.76 m with the
  // vehicle-frame fit over 3 s, 0.48 m with the world-frame fit over 1.5 s. On seed 4's rolling
  // floor (86 s) the world-frame fit is about level with the pair mean: 1.48 against 1.58 m.
  const auto crest_vehicle = run_over_the_crest(transition_guard(2.5, 3));
  const auto crest_world =
      run_over_the_crest(transition_guard(2.5, 1.5, TransitionFitFrame::kWorld));
  std::printf(
      "displacement error over the crest: %.2f m vehicle-frame fit 3 s, %.2f m world-frame "
      "fit 1.5 s\n",
      crest_vehicle.displacement_error_m, crest_world.displacement_error_m);
  EXPECT_GT(crest_world.transitions, 3);
  EXPECT_LT(crest_world.displacement_error_m, 0.5 * crest_vehicle.displacement_error_m);
}

TEST(TiltTransition, CarriedScansTurnTheRadarAboutTheImu) {
  // A transition carries the velocity the accelerometer measures, fitted on the IMU's positions:
  // the IMU's. The radar, on a lever of 1.3 m from it on tiro's vehicle (0.67 m above it), turns
  // about it as the pitch changes: 0.3 m horizontally over the crest of seed 2's ramp. Carried
  // as the radar's own, the velocity left that swing out, and the carried steps ran 0.04-0.10 m
  // per sweep ahead of the truth there. Measured (mean step error over the carried scans): crest
  // 0.048 -> 0.035 m, rolling floor 0.050 -> 0.040 m.
  const auto crest = run_over_the_crest(transition_guard(2.5, 3));
  const auto floor = run_quarry(4, 86, transition_guard(2.5, 3));
  EXPECT_GT(crest.transitions, 3);
  EXPECT_GT(floor.transitions, 10);
  EXPECT_LT(crest.transition_step_error_m, 0.044);
  EXPECT_LT(floor.transition_step_error_m, 0.044);
}

TEST(TiltTransition, CarriesTheVelocityForAtMostTransitionMaxSeconds) {
  // imu.transition_max_s ends a transition that goes on (a trench whose pitch swings +26 ->
  // -32 -> 0 deg kept the guard on for 5.5 s in the independent ditch s4, and the carried
  // velocity fell 0.6-0.9 m/s behind as the vehicle sped up), and the guard then waits for a
  // steady tilt before it can engage again.
  const auto unlimited = run_over_the_crest(transition_guard(0, 0));
  const auto capped = run_over_the_crest(transition_guard(0.5, 0));
  EXPECT_GT(unlimited.longest_transition_s, 1.0);
  // One sweep past the limit at most: the scan that finds it exceeded is the first not carried.
  EXPECT_LE(capped.longest_transition_s, 0.5 + 0.3);
  EXPECT_LT(capped.transitions, unlimited.transitions);
}

// IMU-only streams for the attitude tests: 200 Hz samples of a body at rest whose gyro reads
// bias_rad_s, tilted by the quaternion tilt(t_s), the first moving_s seconds shaken (so that
// the start is taken for a drive), and no samples in [gap_from_s, gap_to_s).
struct ImuStream {
  Eigen::Vector3d bias_rad_s = Eigen::Vector3d::Zero();
  std::function<Eigen::Quaterniond(double)> tilt = [](double) {
    return Eigen::Quaterniond::Identity();
  };
  double moving_s = 0, gap_from_s = -1, gap_to_s = -1;
  /// Vehicle acceleration in the body frame, m/s^2, added to the accelerometer.
  std::function<Eigen::Vector3d(double)> body_accel = [](double) {
    return Eigen::Vector3d::Zero();
  };
};

void feed_imu(Odometry& odom, const ImuStream& st, double from_s, double to_s) {
  std::mt19937 rng(7);
  std::normal_distribution<double> shake(0.0, 0.6);
  for (std::int64_t t_us = std::llround(from_s * 1e6); t_us < std::llround(to_s * 1e6);
       t_us += 5000) {
    const double t_s = t_us * 1e-6;
    if (t_s >= st.gap_from_s && t_s < st.gap_to_s) continue;
    ImuSample s;
    s.t_us = t_us;
    // The tilt's rate, from a central difference: what a gyro on the tilting body reads.
    const Eigen::Quaterniond dq = st.tilt(t_s - 0.0025).conjugate() * st.tilt(t_s + 0.0025);
    const Eigen::AngleAxisd aa(dq);
    s.gyro_rad_s = aa.axis() * aa.angle() / 0.005 + st.bias_rad_s;
    s.accel_m_s2 = st.tilt(t_s).conjugate() * Eigen::Vector3d(0, 0, 9.81) + st.body_accel(t_s);
    if (t_s < st.moving_s) s.accel_m_s2 += Eigen::Vector3d(shake(rng), shake(rng), shake(rng));
    odom.add_imu(s);
  }
}

double tilt_error_deg(const Odometry& odom, const Eigen::Quaterniond& truth) {
  const Eigen::Vector3d up_est = odom.imu_attitude().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0)) * 180 / std::numbers::pi;
}

TEST(Attitude, MovingStartLearnsTheTiltPartOfTheGyroBias) {
  // A bias of 2 and 1.5 times the VN-100 turn-on std on the horizontal axes: more than
  // Madgwick's bounded correction can hold; the integral term learns the excess.
  ImuStream st;
  st.bias_rad_s = Eigen::Vector3d(0.004, -0.003, 0.001);
  st.moving_s = 1.5;
  const auto run = [&](double gain) {
    OdometryConfig cfg;
    cfg.imu.unknown_bias_gain = gain;
    Odometry odom(cfg);
    feed_imu(odom, st, 0, 300);
    return std::pair{odom.gyro_bias(), tilt_error_deg(odom, Eigen::Quaterniond::Identity())};
  };
  const auto [learned, err_deg] = run(OdometryConfig{}.imu.unknown_bias_gain);
  const auto [none, err_none_deg] = run(0);
  std::printf("tilt error after 300 s: %.2f deg learning the bias (%.4f, %.4f), %.2f deg without\n",
              err_deg, learned.x(), learned.y(), err_none_deg);
  // Madgwick's own correction holds up to 2 beta rad/s (its gain acts on the quaternion's
  // rate, half the angular rate), so the learned part need only bring the rest under that.
  const double residual = (st.bias_rad_s - learned).head<2>().norm();
  EXPECT_LT(residual, 2 * OdometryConfig{}.imu.madgwick_beta);
  EXPECT_GT(learned.head<2>().dot(st.bias_rad_s.head<2>()), 0.0);
  EXPECT_LT(err_deg, 0.5);
  EXPECT_EQ(none.head<2>().norm(), 0.0);
  EXPECT_GT(err_none_deg, 5.0);  // 0.005 rad/s against a 0.002 rad/s gain: it runs away
}

TEST(Attitude, RecoversFromATiltChangeHiddenInAnImuGap) {
  // Level until 20 s, then 15 deg of pitch over 1.5 s inside a 2 s gap: the bridge (the mean of
  // the rates either side, both 0) misses all of it.
  ImuStream st;
  st.tilt = [](double t_s) {
    const double f = std::clamp((t_s - 20.2) / 1.5, 0.0, 1.0);
    return Eigen::Quaterniond(
        Eigen::AngleAxisd(f * 15 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()));
  };
  st.gap_from_s = 20;
  st.gap_to_s = 22;
  const Eigen::Quaterniond truth = st.tilt(30);
  const auto run = [&](double recovery_average_s, double until_s) {
    OdometryConfig cfg;
    cfg.imu.recovery_average_s = recovery_average_s;
    Odometry odom(cfg);
    feed_imu(odom, st, 0, until_s);
    EXPECT_FALSE(odom.warnings().empty());
    return tilt_error_deg(odom, truth);
  };
  const double span_s = OdometryConfig{}.imu.recovery_average_s;
  // The test comes 3 accel_lowpass_s (0.3 s) after the gap; 0.2 s later the tilt is already
  // reset (a gain of 0.1 rad/s alone would still be 14 deg off).
  const double reset = run(span_s, 22.5);
  const double recovered = run(span_s, 27);
  const double bridged = run(0, 27);
  std::printf(
      "tilt error after the gap: %.2f deg at 0.5 s, %.2f deg at 5 s; without the "
      "recovery %.2f deg\n",
      reset, recovered, bridged);
  EXPECT_LT(reset, 2.0);
  EXPECT_LT(recovered, 1.0);
  EXPECT_GT(bridged, 13.0);
}

TEST(Attitude, RecoveryAfterAnImuGapAveragesOutTheVehicleAcceleration) {
  // As above, but from the gap on the vehicle surges back and forth along its track (0.8 m/s^2,
  // a 3 s period, as over a rolling quarry floor), which no compensation removes here: the
  // accelerometer's gravity direction swings by 4.7 deg. The running mean over the recovery
  // averages that out; a gain of 0.1 rad/s that followed the accelerometer until it agreed
  // (before session 17) followed the swing and left 2.99 deg rms over the 5-23 s after the gap.
  ImuStream st;
  st.tilt = [](double t_s) {
    const double f = std::clamp((t_s - 20.2) / 1.5, 0.0, 1.0);
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg2rad(f * 15), Eigen::Vector3d::UnitY()));
  };
  st.body_accel = [](double t_s) {
    return Eigen::Vector3d(t_s > 21 ? 0.8 * std::sin(2 * std::numbers::pi * t_s / 3) : 0.0, 0, 0);
  };
  st.gap_from_s = 20;
  st.gap_to_s = 22;
  const Eigen::Quaterniond truth = st.tilt(30);
  Odometry odom(OdometryConfig{});
  feed_imu(odom, st, 0, 27);
  double sum = 0;
  int n = 0;
  for (double t_s = 27; t_s < 45; t_s += 0.5, ++n) {
    feed_imu(odom, st, t_s, t_s + 0.5);
    const double e = tilt_error_deg(odom, truth);
    sum += e * e;
  }
  const double rms_deg = std::sqrt(sum / n);
  std::printf("tilt error rms 5-23 s after the gap: %.2f deg\n", rms_deg);
  EXPECT_LT(rms_deg, 1.0);
}

// A 2 s IMU gap from gap_from_s (after the first IMU sample): true for the IMU samples outside
// it (stream_sim's keep_imu).
std::function<bool(std::int64_t)> outside_a_gap(const sim::Simulator& sim, double gap_from_s) {
  const std::int64_t from_us = sim.imu().front().t_us + std::llround(gap_from_s * 1e6);
  return [from_us](std::int64_t t_us) { return t_us < from_us || t_us > from_us + 2'000'000; };
}

// The gap sweep's 2 s IMU gap on tiro's winter quarry seed 3, from 57.565 s.
std::function<bool(std::int64_t)> outside_the_seed3_gap(const sim::Simulator& sim) {
  return outside_a_gap(sim, 57.565);
}

sim::SimulatorConfig quarry_seed3_first_120s() {
  auto c = sim::make_simulator_config("quarry", "winter", 3);
  c.max_duration_s = 120;
  return c;
}

// Horizontal displacement error from from_s to the end, in the vehicle's frame at from_s, with
// a 2 s gap from gap_from_s cut out of the IMU; on_scan sees every scan from from_s on.
double displacement_error_over_a_gap_m(const sim::Simulator& sim, const OdometryConfig& cfg,
                                       double gap_from_s, double from_s,
                                       const std::function<void(const ScanResult&)>& on_scan = {}) {
  const std::int64_t t_start_us = sim.imu().front().t_us;
  std::vector<StampedPose> poses;
  stream_sim(
      sim, cfg,
      [&](const ScanResult& r) {
        if (r.pose.t_s * 1e6 < double(t_start_us) + from_s * 1e6) return;
        poses.push_back(r.pose);
        if (on_scan) on_scan(r);
      },
      outside_a_gap(sim, gap_from_s));
  if (poses.size() < 2) return 1e9;
  const auto& a = poses.front();
  const auto& b = poses.back();
  return (displacement_in(a.T_world_body, b.T_world_body) -
          displacement_in(truth_at(sim, a), truth_at(sim, b)))
      .head<2>()
      .norm();
}

// The same over the seed-3 gap, from 55 s.
double displacement_error_over_the_seed3_gap_m(
    const sim::Simulator& sim, const OdometryConfig& cfg,
    const std::function<void(const ScanResult&)>& on_scan = {}) {
  return displacement_error_over_a_gap_m(sim, cfg, 57.565, 55, on_scan);
}

TEST(Attitude, RegistrationsRemoveTheTiltErrorAnImuGapLeft) {
  // tiro's winter quarry, seed 3: a 2 s gap from 57.565 s, over a dip in the quarry floor (one of
  // the gap sweep's, scripts/diagnostics/imu_gap_sweep.py). The bridge leaves -3.5 deg of pitch
  // error, which the recovery test does not reset (the accelerometer's low-pass disagrees by less
  // than imu.recovery_tilt_deg then; with the gap 35 ms later it does), and madgwick_beta alone
  // takes half a minute to remove. The tilt aid sees the error as gravity leaking into the
  // accelerometer against the registered positions, and turns it out once a window of them after
  // the gap is in (at 70 s). Measured: 0.24 deg rms over 72-90 s with it, 1.23 deg without (0.23
  // and 1.17 with session 24's yaw prior of 0.005 deg; 0.40 and 1.16 deg with the paper's
  // velocity prior, imu.velocity_gain 1).
  auto sim_cfg = sim::make_simulator_config("quarry", "winter", 3);
  sim_cfg.max_duration_s = 90;
  const sim::Simulator sim(sim_cfg);
  const auto keep_imu = outside_the_seed3_gap(sim);
  const std::int64_t t_start_us = sim.imu().front().t_us;
  struct Aided {
    double tilt_rms_deg, largest_aid_deg;  ///< over 72-90 s; the largest correction, any time
  };
  const auto run = [&](double window_s) {
    OdometryConfig cfg;
    without_transition_guard(cfg);
    cfg.imu.tilt_aid_window_s = window_s;
    double sum_sq = 0, largest_aid_deg = 0;
    int n = 0;
    stream_sim(
        sim, cfg,
        [&](const ScanResult& r) {
          largest_aid_deg = std::max(largest_aid_deg, r.diag.tilt_aid_deg);
          const auto t_us = std::int64_t(std::llround(r.pose.t_s * 1e6));
          if (t_us < t_start_us + 72'000'000) return;
          const Eigen::Vector2d d = (roll_pitch_yaw(r.pose.T_world_body.linear()) -
                                     roll_pitch_yaw(sim.truth_at_us(t_us).linear()))
                                        .head<2>();
          sum_sq += std::pow(rad2deg(d.norm()), 2);
          ++n;
        },
        keep_imu);
    return Aided{n > 0 ? std::sqrt(sum_sq / n) : 1e9, largest_aid_deg};
  };
  const Aided aided = run(10), unaided = run(0);
  std::printf(
      "tilt error rms 72-90 s, 2 s IMU gap at 57.6 s: %.2f deg aided (largest correction %.2f "
      "deg), %.2f deg not\n",
      aided.tilt_rms_deg, aided.largest_aid_deg, unaided.tilt_rms_deg);
  EXPECT_LT(aided.tilt_rms_deg, 0.6);
  EXPECT_LT(aided.tilt_rms_deg, 0.5 * unaided.tilt_rms_deg);
  EXPECT_GT(aided.largest_aid_deg, 2.0);  // the error the gap left, in one correction
  EXPECT_EQ(unaided.largest_aid_deg, 0.0);
}

TEST(VelocityFilter, TheTiltAidKeepsItFromRunningAwayAfterAnImuGap) {
  // imu.velocity_gain 0.3 (default): the accelerometer carries the velocity, each registration
  // pulls it by the gain, capped. The same 2 s gap as above leaves -3.5 deg of pitch error,
  // which leaks 0.6 m/s^2 of gravity into the accelerometer, more than the capped pull follows:
  // without the tilt aid the velocity runs off (over the gap sweep this run had the worst ratio
  // to its gapless run, 6.72; 2.13 with the aid). Measured here, the horizontal displacement
  // error from 55 s to 120 s in the vehicle's frame at 55 s: 1.99 m with the aid, 11.65 m without
  // (2.22 and 10.48 m before the feed took the IMU sample past each sweep's end, as the CLI
  // does; 2.04 and 10.77 m with session 24's yaw prior of 0.005 deg).
  const sim::Simulator sim(quarry_seed3_first_120s());
  const auto displacement_error_m = [&](double window_s) {
    OdometryConfig cfg;
    without_transition_guard(cfg);
    cfg.imu.tilt_aid_window_s = window_s;
    return displacement_error_over_the_seed3_gap_m(sim, cfg);
  };
  const double aided_m = displacement_error_m(10), unaided_m = displacement_error_m(0);
  std::printf("displacement error 55-120 s over a 2 s IMU gap: %.2f m aided, %.2f m not\n", aided_m,
              unaided_m);
  EXPECT_LT(aided_m, 3.0);
  EXPECT_LT(aided_m, 0.5 * unaided_m);
}

TEST(TiltTransition, CarriesConstantVelocityAfterAnImuGap) {
  // imu.transition_gap_wait_s: a 2 s IMU gap at 76.845 s on tiro's winter quarry seed 1 (one of
  // the gap sweep's, scripts/diagnostics/imu_gap_sweep.py) leaves about 2 deg of pitch error,
  // under the reset's threshold. With the guard and velocity_at_imu on, each transition in the
  // next seconds carried that leak of gravity (the carried speed 1 m/s too fast; KITTI 2-D 7.03 %
  // against 0.71 % gapless on the recorded session). For the wait the transitions carry their
  // velocity unchanged: 1.09 %. Measured here: 0.80 m against 6.88 m (0.16 m with the guard
  // standing aside for the wait instead, which lost over the sweep's other gaps).
  auto sim_cfg = sim::make_simulator_config("quarry", "winter", 1);
  sim_cfg.max_duration_s = 100;
  const sim::Simulator sim(sim_cfg);
  const auto displacement_error_m = [&](double wait_s) {
    OdometryConfig cfg;
    cfg.imu.transition_tilt_deg = 3;
    cfg.imu.velocity_at_imu = true;
    cfg.imu.transition_gap_wait_s = wait_s;
    return displacement_error_over_a_gap_m(sim, cfg, 76.845, 75);
  };
  const double waited_m = displacement_error_m(10), unwaited_m = displacement_error_m(0);
  std::printf(
      "displacement error 75-100 s over a 2 s IMU gap at 76.8 s, guard on: %.2f m with "
      "the wait, %.2f m without\n",
      waited_m, unwaited_m);
  EXPECT_LT(waited_m, 0.5 * unwaited_m);
}

TEST(YoungSubmaps, AreNotLeanedOnWhileTheRegistrationsDisagreeWithThePrior) {
  // submaps.young_submap_scans (off by default) leans the translation of registrations against a
  // one-scan submap on the velocity prior. After the 2 s IMU gap of the test above the velocity
  // the prior carries is off by 0.7-1.4 m/s for 15 s (-3.5 deg of pitch error leaks gravity into
  // it); the check (submaps.young_submap_check_s) lets the option act only while the
  // registrations against grown submaps agree with the prior. With the option, the horizontal
  // displacement error from 55 s to 120 s: 4.94 m with the check (no scan leaned on the prior in
  // the 16 s after the gap), 6.04 m without it (3 did); 1.99 m with the option off (4.50, 6.04
  // and 2.22 m before the feed took the IMU sample past each sweep's end: one sample moves the
  // checked run by 0.4 m, so the error is asked only to be smaller). Six gap starts
  // 0.1-0.4 s either side (tiro run on the session with the gap cut out, the same window): with
  // and without the check within 0.02 m at four, 1.10 -> 0.82 m and 0.07 -> 0.32 m at two; the
  // checked option beats off at five of six (docs/benchmark.md, session 27).
  const sim::Simulator sim(quarry_seed3_first_120s());
  const std::int64_t t_start_us = sim.imu().front().t_us;
  struct Outcome {
    double error_m;
    int leaned_after_gap;
  };
  const auto run_with_check = [&](double check_s) {
    OdometryConfig cfg;
    without_transition_guard(cfg);
    cfg.submaps.young_submap_scans = 1;
    cfg.submaps.young_submap_check_s = check_s;
    int leaned_after_gap = 0;
    const double error_m =
        displacement_error_over_the_seed3_gap_m(sim, cfg, [&](const ScanResult& r) {
          leaned_after_gap +=
              r.diag.young_submap_prior && r.pose.t_s * 1e6 < double(t_start_us) + 75e6;
        });
    return Outcome{error_m, leaned_after_gap};
  };
  const Outcome checked = run_with_check(1.0), unchecked = run_with_check(0);
  std::printf(
      "displacement error 55-120 s with young_submap_scans 1: %.2f m checked, %.2f m not; "
      "scans leaned on the prior within 16 s after the gap: %d checked, %d not\n",
      checked.error_m, unchecked.error_m, checked.leaned_after_gap, unchecked.leaned_after_gap);
  // The mechanism: while the prior is off, the check keeps the option from acting at all.
  EXPECT_EQ(checked.leaned_after_gap, 0);
  EXPECT_GT(unchecked.leaned_after_gap, 0);
  // And what it is for.
  EXPECT_LT(checked.error_m, unchecked.error_m);
}

TEST(Attitude, FollowsTheTruthOverARampWithTheDefaultGain) {
  // imu.madgwick_beta: the accelerometer's pull on roll and pitch. Over the ramp and its crest the
  // vehicle's own acceleration is only partly removed from the gravity reference (the along-track
  // part comes from registered speeds a second old), so a large gain turns it into tilt error,
  // while the bias-corrected gyro alone drifts far less. Measured here: beta 0.01 gives 0.84 deg
  // rms (3.3 deg at worst), the default 0.002 gives 0.27 deg (0.8 deg).
  const auto old_gain = run_over_the_crest([](OdometryConfig& c) { c.imu.madgwick_beta = 0.01; });
  const auto with_default = run_over_the_crest([](OdometryConfig&) {});
  EXPECT_LT(with_default.tilt_error_rms_deg, 0.8 * old_gain.tilt_error_rms_deg);
  EXPECT_LT(with_default.tilt_error_max_deg, 1.0);
}

TEST(TiltTransition, NeverTriggersOnFlatGround) {
  // Red is flat: a guard that fired there would replace good registrations by dead reckoning.
  auto sim_cfg = sim::make_simulator_config("red", "summer", 1);
  sim_cfg.max_duration_s = 40;
  const sim::Simulator sim(sim_cfg);
  OdometryConfig cfg;
  cfg.imu.transition_tilt_deg = 3;
  cfg.imu.transition_window_s = 1.0;
  int transitions = 0, registered = 0;
  stream_sim(sim, cfg, [&](const ScanResult& r) {
    transitions += r.diag.tilt_transition;
    registered += r.diag.status == ScanStatus::kRegistered;
  });
  EXPECT_GT(registered, 80);
  EXPECT_EQ(transitions, 0);
}

TEST(OnlineYawBias, LearnsAGyroBiasTheStaticWindowMissed) {
  // Flat red streets, with a constant extra bias on the IMU's up axis from the end of the
  // static window on: the window cannot see it, so only the online estimate can. It is three
  // times the filter's initial uncertainty (a VN-100's white noise averaged over the 10 s
  // window, 2e-5 rad/s), so it dominates the simulated gyro's own residual bias.
  const RedStreets red;
  const sim::Simulator& sim = red.sim;
  const OdometryConfig& base = red.base;
  const Eigen::Vector3d& up_imu = red.up_imu;
  constexpr double kExtraBias_rad_s = 6e-5;
  auto imu = sim.imu();
  const std::int64_t window_end_us =
      imu.front().t_us + std::int64_t(base.imu.static_window_s * 1e6) + 500000;
  for (auto& s : imu)
    if (s.t_us > window_end_us) s.gyro_rad_s += kExtraBias_rad_s * up_imu;

  struct Outcome {
    double late_drift_deg;  ///< growth of the heading error over the last 50 s
    double online_bias_rad_s;
  };
  const auto run = [&](bool online) {
    OdometryConfig cfg = base;
    cfg.imu.online_yaw_bias = online;
    Odometry odom(cfg);
    const std::vector<StampedPose> poses = run_with_imu(sim, imu, odom);
    EXPECT_GT(poses.size(), 400u);
    std::size_t k = poses.size() - 1;
    while (k > 0 && poses.back().t_s - poses[k].t_s < 50) --k;
    return Outcome{std::abs(heading_error_deg(sim, poses, poses.back()) -
                            heading_error_deg(sim, poses, poses[k])),
                   up_imu.dot(odom.gyro_bias())};
  };
  const Outcome on = run(true), off = run(false);
  std::printf(
      "heading drift over the last 50 s: %.3f deg with the online bias, %.3f without; "
      "bias seen %.2e rad/s\n",
      on.late_drift_deg, off.late_drift_deg, on.online_bias_rad_s - off.online_bias_rad_s);
  // Without it the heading runs off at a part of the extra bias (0.17 deg per 50 s, less the
  // registration's pull). With it the filter has taken up more than half of the bias by then
  // (measured with the yaw prior's default of 0.02 deg per sweep: 4.3e-5 of 6e-5 rad/s, drift
  // 0.04 against 0.12 deg; with 0.005 it was 3.7e-5, 0.10 against 0.20 deg; its turn-rate term
  // takes part of what the turns show).
  EXPECT_GT(off.late_drift_deg, 0.1);
  EXPECT_LT(on.late_drift_deg, 0.65 * off.late_drift_deg);
  EXPECT_NEAR(on.online_bias_rad_s - off.online_bias_rad_s, kExtraBias_rad_s,
              0.5 * kExtraBias_rad_s);
}

TEST(YawPrior, LetsTheMapHoldTheHeadingAgainstAGyroScaleError) {
  // A MEMS gyro reads turns a few tenths of a percent too large or too small (the independent
  // world draws 0.1-0.3 % per axis). That error has the sign of the turn on every scan, so a yaw
  // prior sized for the gyro's white noise alone (0.005 deg per sweep) lets all of it through:
  // on the independent quarry the heading gained the generator's 0.22 % of the turns. With the
  // default (0.02 deg) the registrations against the map take part of it out (there: 0.10 %).
  // Flat red streets, the up-axis rate read 0.3 % large from the start, against the same run
  // without the error.
  const RedStreets red;
  const sim::Simulator& sim = red.sim;
  const OdometryConfig& base = red.base;
  const Eigen::Vector3d& up_imu = red.up_imu;
  constexpr double kScaleError = 0.003;
  const std::vector<ImuSample> exact = sim.imu();
  std::vector<ImuSample> scaled = exact;
  for (auto& s : scaled) s.gyro_rad_s += kScaleError * up_imu.dot(s.gyro_rad_s) * up_imu;
  // What the scale error adds to the heading error: the largest difference over the run between
  // the heading of the run on `scaled` and that on `exact`, and the heading turned through.
  struct Outcome {
    double added_error_deg = 0, turned_deg = 0;
  };
  const auto run = [&](double prior_sigma_yaw_deg) {
    OdometryConfig cfg = base;
    cfg.icp.prior_sigma_yaw_deg = prior_sigma_yaw_deg;
    Odometry odom_exact(cfg), odom_scaled(cfg);
    const std::vector<StampedPose> a = run_with_imu(sim, exact, odom_exact);
    const std::vector<StampedPose> b = run_with_imu(sim, scaled, odom_scaled);
    EXPECT_GT(a.size(), 400u);
    EXPECT_EQ(a.size(), b.size());
    Outcome o;
    for (std::size_t k = 1; k < std::min(a.size(), b.size()); ++k) {
      const double added =
          std::abs(heading_error_deg(sim, b, b[k]) - heading_error_deg(sim, a, a[k]));
      o.added_error_deg = std::max(o.added_error_deg, added);
      const auto truth = [&](const StampedPose& p) {
        return heading_rad(truth_at(sim, p).linear());
      };
      o.turned_deg +=
          std::abs(std::remainder(truth(a[k]) - truth(a[k - 1]), 2 * std::numbers::pi)) * 180 /
          std::numbers::pi;
    }
    return o;
  };
  const Outcome tight = run(0.005), with_default = run(OdometryConfig{}.icp.prior_sigma_yaw_deg);
  std::printf(
      "turned through %.0f deg; the scale error adds at most %.3f deg of heading error "
      "with the default yaw prior, %.3f deg with 0.005 deg per sweep\n",
      tight.turned_deg, with_default.added_error_deg, tight.added_error_deg);
  // The tight prior passes nearly all of the error on (measured 0.53 deg against 0.3 % of 186 deg,
  // 0.56); the default about two thirds of that (0.34 deg; its mean over the run 0.18 against
  // 0.28 deg). The map's pull takes tens of seconds, so a longer run keeps less.
  EXPECT_GT(tight.added_error_deg, 0.7 * kScaleError * tight.turned_deg);
  EXPECT_LT(with_default.added_error_deg, 0.75 * tight.added_error_deg);
}
