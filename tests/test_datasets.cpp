// Boreas and Oxford sequences through `tiro run`: each layout written by the test from a
// simulated drive, detected, run radar-only (neither ships an IMU tiro reads) and scored against
// its own ground-truth file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_helpers.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/io/polar_datasets.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

using namespace tiro;
namespace fs = std::filesystem;

namespace {

sim::Simulator drive(double seconds) {
  auto cfg = sim::make_simulator_config("red", "summer", 6, "");
  cfg.max_duration_s = seconds;
  cfg.scenario.static_start_s = 2;  // radar-only needs no static window; spend the time driving
  return sim::Simulator(cfg);
}

/// The scan resampled to another dataset's bins: bin j of the target holds the simulated bin
/// nearest to its range.
PolarScan resample(const PolarScan& s, const io::PolarLayout& to, std::uint8_t flag) {
  PolarScan out = s;
  out.num_bins = to.expected_bins;
  out.range_resolution_m = to.range_resolution_m;
  out.range_offset_m = to.range_offset_m;
  out.intensity.assign(s.num_azimuths() * std::size_t(out.num_bins), 0);
  out.row_flag.assign(s.num_azimuths(), flag);
  for (std::size_t a = 0; a < s.num_azimuths(); ++a)
    for (int j = 0; j < out.num_bins; ++j) {
      const long i =
          std::lround((j * to.range_resolution_m + to.range_offset_m - s.range_offset_m) /
                      s.range_resolution_m);
      if (i >= 0 && i < s.num_bins) out.row(a)[j] = s.row(a)[i];
    }
  return out;
}

/// x y z roll pitch yaw of a pose, rotation = Rz(yaw) Ry(pitch) Rx(roll), as both layouts store it.
std::array<double, 6> xyzrpy(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d rpy = roll_pitch_yaw(T.rotation());
  return {T.translation().x(), T.translation().y(), T.translation().z(), rpy.x(), rpy.y(), rpy.z()};
}

void write_matrix(const fs::path& p, const Eigen::Isometry3d& T) {
  std::ofstream f(p);
  f.precision(17);
  for (int r = 0; r < 4; ++r)
    f << T.matrix()(r, 0) << " " << T.matrix()(r, 1) << " " << T.matrix()(r, 2) << " "
      << T.matrix()(r, 3) << "\n";
}

void expect_radar_only_run_tracks(const fs::path& seq, const std::string& layout) {
  const auto out = seq.parent_path() / ("run_" + layout);
  const auto r = test::run_tiro("run " + seq.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("is a " + layout + " sequence (detected"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("has no IMU: method tiro fell back to radar-only"), std::string::npos);
  const auto j = test::read_json(out / "summary.json");
  EXPECT_EQ(j["method"], "radar-only");
  ASSERT_TRUE(j.contains("ape_rmse_2d_m")) << "ground truth was not read";
  std::printf("%s: %d scans, 2-D APE %.2f m, KITTI %.2f %%\n", layout.c_str(),
              j["scans"].get<int>(), j["ape_rmse_2d_m"].get<double>(),
              j["eval_2d"]["kitti_t_err_pct"].get<double>());
  // Radar-only over ~100 m of street: metres of drift at most, not a lost or mirrored track.
  EXPECT_LT(j["ape_rmse_2d_m"].get<double>(), 3.0);
  EXPECT_GT(j["eval_2d"]["ref_path_length_m"].get<double>(), 90.0);
}

}  // namespace

TEST(Datasets, BoreasSequenceIsDetectedRunRadarOnlyAndScored) {
  const auto sim = drive(70);
  const auto dir = test::temp_dir("boreas") / "boreas-2025-01-04-12-00";
  fs::create_directories(dir / "radar");
  fs::create_directories(dir / "calib");
  fs::create_directories(dir / "applanix");
  const auto calib = sim.calibration();
  const Eigen::Isometry3d T_base_radar = calib.lookup("base_link", "navtech");
  // Boreas's chain: applanix <- lidar -> radar; here applanix = base_link, lidar = robosense.
  write_matrix(dir / "calib" / "T_applanix_lidar.txt", calib.lookup("base_link", "robosense"));
  write_matrix(dir / "calib" / "T_radar_lidar.txt", calib.lookup("navtech", "robosense"));
  std::ofstream poses(dir / "applanix" / "radar_poses.csv");
  poses << "GPSTime,easting,northing,altitude,vel_east,vel_north,vel_up,roll,pitch,heading,"
           "angvel_z,angvel_y,angvel_x\n";
  poses.precision(17);
  for (std::size_t i = 0; i < sim.num_scans(); ++i) {
    const PolarScan rendered = sim.scan(i);
    const PolarScan s = resample(rendered, io::boreas_layout(rendered.t_us), 0);
    const std::int64_t mid = s.azimuth_t_us[s.num_azimuths() / 2];
    io::write_polar_png((dir / "radar" / (std::to_string(mid) + ".png")).string(), s);
    const auto v = xyzrpy(sim.truth_at_us(mid) * T_base_radar);
    poses << mid << "," << v[0] << "," << v[1] << "," << v[2] << ",0,0,0," << v[3] << "," << v[4]
          << "," << v[5] << ",0,0,0\n";
  }
  poses.close();
  EXPECT_EQ(io::detect_sequence_format(dir.string()), io::SequenceFormat::kBoreas);
  const io::BoreasSource src(dir.string());
  EXPECT_EQ(src.scan(0).num_bins, 3360);
  EXPECT_TRUE(src.calibration().lookup("base_link", "navtech").isApprox(T_base_radar, 1e-9));
  expect_radar_only_run_tracks(dir, "boreas");
}

TEST(Datasets, OxfordSequenceIsDetectedRunRadarOnlyAndScored) {
  const auto sim = drive(70);
  const auto dir = test::temp_dir("oxford") / "2019-01-10-11-46-21-radar-oxford-10k";
  fs::create_directories(dir / "radar");
  fs::create_directories(dir / "gt");
  const Eigen::Isometry3d T_base_radar = sim.calibration().lookup("base_link", "navtech");
  std::ofstream stamps(dir / "radar.timestamps"), gt(dir / "gt" / "radar_odometry.csv");
  gt << "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw,source_radar_timestamp,"
        "destination_radar_timestamp\n";
  gt.precision(17);
  Eigen::Isometry3d previous;
  std::int64_t previous_t = 0;
  for (std::size_t i = 0; i < sim.num_scans(); ++i) {
    const PolarScan s = resample(sim.scan(i), io::oxford_layout(), 255);
    io::write_polar_png((dir / "radar" / (std::to_string(s.t_us) + ".png")).string(), s);
    stamps << s.t_us << " 1\n";
    const Eigen::Isometry3d T_world_radar = sim.truth_at_us(s.t_us) * T_base_radar;
    if (i > 0) {
      const auto v = xyzrpy(previous.inverse() * T_world_radar);
      gt << s.t_us << "," << previous_t << "," << v[0] << "," << v[1] << "," << v[2] << "," << v[3]
         << "," << v[4] << "," << v[5] << "," << s.t_us << "," << previous_t << "\n";
    }
    previous = T_world_radar;
    previous_t = s.t_us;
  }
  stamps.close();
  gt.close();
  EXPECT_EQ(io::detect_sequence_format(dir.string()), io::SequenceFormat::kOxford);
  EXPECT_EQ(io::OxfordSource(dir.string()).scan(0).num_bins, 3768);
  expect_radar_only_run_tracks(dir, "oxford");
}

TEST(Datasets, UnknownLayoutsAndForcedFormatsAreNamed) {
  const auto dir = test::temp_dir("layouts");
  fs::create_directories(dir / "empty");
  const auto r =
      test::run_tiro("run " + (dir / "empty").string() + " --out " + (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a known sequence layout"), std::string::npos) << r.output;
  fs::create_directories(dir / "ambiguous" / "radar");
  std::string msg;
  try {
    io::detect_sequence_format((dir / "ambiguous").string());
  } catch (const io::InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("pass --format boreas or --format oxford"), std::string::npos) << msg;
  // Forced to Boreas, the same folder is read as one, and what is missing is named.
  const auto forced = test::run_tiro("run " + (dir / "ambiguous").string() +
                                     " --format boreas --out " + (dir / "run2").string());
  EXPECT_EQ(forced.exit_code, 2);
  EXPECT_NE(forced.output.find("no .png files"), std::string::npos) << forced.output;
  EXPECT_THROW(io::parse_sequence_format("kitti"), io::ConfigError);
}
