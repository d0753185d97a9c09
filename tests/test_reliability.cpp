// Reliability: broken and awkward inputs give a clear error or a documented fallback, and a run
// never loses the trajectory it has so far.
#include <gtest/gtest.h>
#include <libdeflate.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "imu_offset.hpp"
#include "pipeline.hpp"
#include "test_helpers.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/fomo_session.hpp"
#include "tiro/io/frame_tree.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/io/png.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/io/trajectory_io.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

using namespace tiro;
namespace fs = std::filesystem;

namespace {

using test::read_json;

// A scan of `rows` azimuths 625 us apart from t0_us, every bin at intensity 9.
PolarScan uniform_scan(int rows, int bins, std::int64_t t0_us) {
  PolarScan s;
  s.num_bins = bins;
  for (int a = 0; a < rows; ++a) {
    s.azimuth_t_us.push_back(t0_us + 625 * a);
    s.encoder.push_back(std::uint16_t(14 * a));
    s.azimuth_rad.push_back(0);
    s.row_flag.push_back(0);
  }
  s.t_us = t0_us;
  s.intensity.assign(std::size_t(rows) * bins, 9);
  return s;
}

// A simulated session with faults injected into its scans and IMU log.
class FaultySource : public io::SequenceSource {
 public:
  explicit FaultySource(const sim::Simulator& sim) : sim_(sim) {}
  std::string name() const override { return "faulty-" + sim_.name(); }
  std::size_t num_scans() const override { return sim_.num_scans() - first_scan; }
  PolarScan scan(std::size_t i) const override {
    if (scan_fault) scan_fault(i);
    return sim_.scan(first_scan + (replace_scan ? replace_scan(i) : i));
  }
  std::vector<ImuSample> imu() const override {
    auto all = sim_.imu();
    for (auto& s : all) s.t_us += imu_late_us;
    if (!keep_imu) return all;
    std::vector<ImuSample> kept;
    for (const auto& s : all)
      if (keep_imu(s.t_us)) kept.push_back(s);
    return kept;
  }
  io::FrameTree calibration() const override { return sim_.calibration(); }
  std::optional<Trajectory> ground_truth() const override { return sim_.ground_truth(); }

  std::function<void(std::size_t)> scan_fault;           ///< throws for a broken scan
  std::function<std::size_t(std::size_t)> replace_scan;  ///< which scan to deliver instead
  std::function<bool(std::int64_t)> keep_imu;            ///< IMU samples to keep
  std::size_t first_scan = 0;                            ///< scans before it are left out
  std::int64_t imu_late_us = 0;  ///< added to every IMU stamp (an IMU clock running late)

 private:
  const sim::Simulator& sim_;
};

// The reliability runs: the winter quarry's static start, the 26 deg descent and more, cut
// where the vehicle has driven 125 m so that the 2-D KITTI score has 100 m segments whatever
// speed the simulated driver chooses.
const sim::Simulator& quarry() {
  static const sim::Simulator s([] {
    auto c = sim::make_simulator_config("quarry", "winter", 3);
    c.max_distance_m = 125;
    return c;
  }());
  return s;
}

cli::RunSummary run(const io::SequenceSource& src, const std::string& name, bool strict = false,
                    const std::string& config_yaml = "") {
  cli::RunOptions opt;
  if (!config_yaml.empty()) {
    opt.config_path = (test::temp_dir(name + "_cfg") / "odom.yaml").string();
    std::ofstream(opt.config_path) << config_yaml;
  }
  opt.progress = false;
  opt.print_config = false;
  opt.strict = strict;
  return cli::run_pipeline(src, opt, test::temp_dir(name).string());
}

double t_err_2d(const cli::RunSummary& s) { return s.eval2d->kitti.t_err_pct; }

}  // namespace

TEST(Reliability, PngHeaderClaimingAHugeImageIsRejectedBeforeAllocating) {
  // A valid small scan PNG whose IHDR is rewritten to claim 2^20 x 2^20 pixels.
  const PolarScan s = uniform_scan(4, 20, 1000);
  auto png = io::encode_png_gray8(io::polar_scan_to_image(s));
  auto put_be32 = [&](std::size_t at, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) png[at + k] = std::uint8_t(v >> (24 - 8 * k));
  };
  put_be32(16, 1u << 20);  // IHDR data starts at byte 16: width, then height
  put_be32(20, 1u << 20);
  put_be32(29, libdeflate_crc32(0, &png[12], 17));  // CRC over "IHDR" + 13 data bytes
  const auto dir = test::temp_dir("png_bomb");
  const auto path = (dir / "1000.png").string();
  io::write_file_bytes(path, png);
  const auto msg = test::error_of([&] { io::read_polar_png(path, io::fomo_layout()); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("header claims 1048576 x 1048576"), std::string::npos) << msg;
}

TEST(Reliability, FaultOutsideTheReadersKeepsTheTrajectoryAndTheSummary) {
  FaultySource src(quarry());
  src.scan_fault = [](std::size_t i) {
    if (i == 60) throw std::runtime_error("simulated fault");
  };
  const auto dir = test::temp_dir("fault");
  cli::RunOptions opt;
  opt.progress = opt.print_config = false;
  const auto sum = cli::run_pipeline(src, opt, dir.string());
  EXPECT_NE(sum.error.find("scan 60"), std::string::npos) << sum.error;
  EXPECT_NE(sum.error.find("simulated fault"), std::string::npos) << sum.error;
  EXPECT_EQ(sum.scans, 60);
  const auto j = read_json(dir / "summary.json");
  EXPECT_NE(j["error"].get<std::string>().find("scan 60"), std::string::npos);
  EXPECT_EQ(
      io::read_trajectory((dir / "trajectory.tum").string(), io::TrajectoryFormat::kTum).size(),
      60u);
}

TEST(Reliability, UnreadableScanIsSkippedAndTheRunGoesOnUnlessStrict) {
  const auto clean = run(quarry(), "skip_clean");
  FaultySource src(quarry());
  src.scan_fault = [](std::size_t i) {
    if (i == 200) throw io::InputError("navtech/123.png", "truncated PNG: no IEND chunk");
  };
  const auto sum = run(src, "skip");
  EXPECT_TRUE(sum.error.empty()) << sum.error;
  EXPECT_EQ(sum.skipped_scans, 1);
  EXPECT_EQ(sum.scans, clean.scans - 1);
  bool warned = false;
  for (const auto& w : sum.warnings) warned |= w.find("navtech/123.png") != std::string::npos;
  EXPECT_TRUE(warned);
  ASSERT_TRUE(sum.eval2d && clean.eval2d);
  EXPECT_LE(t_err_2d(sum), 1.5 * t_err_2d(clean)) << "clean " << t_err_2d(clean);

  const auto strict = run(src, "skip_strict", /*strict=*/true);
  EXPECT_NE(strict.error.find("navtech/123.png"), std::string::npos) << strict.error;
  EXPECT_EQ(strict.scans, 200);
}

// A radar that sees only what moves with the vehicle: scans 100..105 (1.5 s of driving) carry
// scan 99's image under their own stamps, so each registers as "no motion". This is the stall at
// the foot of the independent quarry's 26 deg climb, made total. With the paper's constant-velocity
// prior the velocity decays to zero there, and the first real scan after it starts from rest; the
// accelerometer-carried velocity (imu.velocity_gain) keeps the speed through it.
TEST(Reliability, RadarThatSeesNoMotionKeepsTheAccelerometersSpeed) {
  class StaleImage : public FaultySource {
   public:
    using FaultySource::FaultySource;
    PolarScan scan(std::size_t i) const override {
      PolarScan s = FaultySource::scan(i);
      if (i >= 100 && i < 106) s.intensity = FaultySource::scan(99).intensity;
      return s;
    }
  };
  const StaleImage src(quarry());
  const auto paper = run(src, "stale_paper", false, "imu:\n  velocity_gain: 1\n");
  const auto filtered = run(src, "stale_filtered", false, "imu:\n  velocity_gain: 0.3\n");
  ASSERT_TRUE(paper.eval2d && filtered.eval2d);
  std::printf("2-D APE: paper's prior %.2f m, velocity filter %.2f m\n", paper.eval2d->ape_rmse_m,
              filtered.eval2d->ape_rmse_m);
  // Measured 3.71 m against 2.89 m; without the filter the two runs are the same run.
  EXPECT_LT(filtered.eval2d->ape_rmse_m, 0.8 * paper.eval2d->ape_rmse_m);
}

TEST(Reliability, FrozenRadarRepeatsAreSkippedAndStampsOnlyIncrease) {
  FaultySource src(quarry());
  // The driver froze: scans 100..119 are scan 99 again (its own embedded stamps).
  src.replace_scan = [](std::size_t i) { return i >= 100 && i < 120 ? std::size_t(99) : i; };
  const auto dir = test::temp_dir("frozen");
  cli::RunOptions opt;
  opt.progress = opt.print_config = false;
  const auto sum = cli::run_pipeline(src, opt, dir.string());
  EXPECT_EQ(sum.skipped_scans, 20);
  const auto traj =
      io::read_trajectory((dir / "trajectory.tum").string(), io::TrajectoryFormat::kTum);
  for (std::size_t k = 1; k < traj.size(); ++k) ASSERT_GT(traj[k].t_s, traj[k - 1].t_s) << k;
  // skipped.csv (the report marks them on the track): each repeat by its index in the source,
  // placed after the pose of scan 99.
  std::ifstream sk(dir / "skipped.csv");
  std::string line;
  std::getline(sk, line);
  EXPECT_EQ(line, "scan,after_t_s,reason");
  std::vector<int> indices;
  while (std::getline(sk, line)) {
    indices.push_back(std::stoi(line.substr(0, line.find(','))));
    const double after = std::stod(line.substr(line.find(',') + 1));
    EXPECT_NEAR(after, traj[99].t_s, 1e-6) << line;
  }
  ASSERT_EQ(indices.size(), 20u);
  EXPECT_EQ(indices.front(), 100);
  EXPECT_EQ(indices.back(), 119);
}

TEST(Reliability, ScanFileWhoseStampsDoNotMatchItsNameIsRejected) {
  // On disk the same frozen radar shows as one scan copied under later names.
  const auto dir = test::temp_dir("frozen_disk");
  fs::create_directories(dir / "navtech");
  const PolarScan s = uniform_scan(400, 20, 1000000);
  io::write_polar_png((dir / "navtech/1000000.png").string(), s);
  fs::copy_file(dir / "navtech/1000000.png", dir / "navtech/1250000.png");
  io::FomoSessionReader reader(dir.string());
  EXPECT_NO_THROW(reader.read_scan(0));
  const auto msg = test::error_of([&] { reader.read_scan(1); });
  EXPECT_NE(msg.find("1250000.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not match the file name"), std::string::npos) << msg;
}

TEST(Reliability, HugeOrNonFiniteQuaternionInTransformsJsonIsRejected) {
  const auto dir = test::temp_dir("quat");
  const auto path = (dir / "transforms.json").string();
  std::ofstream(path) << R"([{"from": "base_link", "to": "navtech",
      "position": {"x": 0, "y": 0, "z": 0.6},
      "orientation": {"w": 1e200, "x": 1e200, "y": 0, "z": 0}}])";
  const auto msg = test::error_of([&] { io::read_transforms_json(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("base_link -> navtech"), std::string::npos) << msg;
  std::ofstream(path) << R"([{"from": "base_link", "to": "navtech",
      "position": {"x": 0, "y": 0, "z": 0.6},
      "orientation": {"w": 0.9, "x": 0, "y": 0, "z": 0}}])";
  EXPECT_NE(test::error_of([&] { io::read_transforms_json(path); }).find("quaternion norm 0.9"),
            std::string::npos);
}

TEST(Reliability, ConfigKeysValuesAndRangesAreCheckedWithFileAndKeyPath) {
  const auto dir = test::temp_dir("yaml");
  const auto path = (dir / "odom.yaml").string();
  auto load_error = [&](const std::string& text) {
    std::ofstream(path) << text;
    OdometryConfig cfg;
    return test::error_of([&] { io::load_odometry_config(path, cfg); });
  };
  auto msg = load_error("registration:\n  ? [a, b]\n  : 1\n");
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("under 'registration' is not a plain string"), std::string::npos) << msg;
  msg = load_error("registration:\n  max_correction_m: .nan\n");
  EXPECT_NE(msg.find("registration.max_correction_m' must be a finite number"), std::string::npos)
      << msg;
  msg = load_error("registration:\n  max_correction_deg: .inf\n");
  EXPECT_NE(msg.find("registration.max_correction_deg"), std::string::npos) << msg;
  msg = load_error("registration:\n  max_iterations: 100000\n");
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("max_iterations must be in 1..1000"), std::string::npos) << msg;
  EXPECT_EQ(load_error("registration:\n  max_iterations: 30\n"), "");
  msg = load_error("submaps:\n  young_submap_prior_sigma_m: 0\n");
  EXPECT_NE(msg.find("submaps.young_submap_prior_sigma_m must be > 0"), std::string::npos) << msg;
  msg = load_error("submaps:\n  young_submap_scans: -1\n");
  EXPECT_NE(msg.find("submaps.young_submap_scans must be >= 0"), std::string::npos) << msg;
  EXPECT_EQ(load_error("submaps:\n  young_submap_scans: 1\n"), "");
  msg = load_error("submaps:\n  young_submap_check_s: -1\n");
  EXPECT_NE(msg.find("submaps.young_submap_check_s must be >= 0"), std::string::npos) << msg;
  msg = load_error("submaps:\n  young_submap_max_prior_error_m_s: 0\n");
  EXPECT_NE(msg.find("submaps.young_submap_max_prior_error_m_s must be > 0"), std::string::npos)
      << msg;
  EXPECT_EQ(load_error("submaps:\n  young_submap_check_s: 0\n"), "");
}

TEST(Reliability, BadCommandLineNumbersAreRejectedAtParseTime) {
  const auto dir = test::temp_dir("cli_args");
  const auto out = (dir / "x").string();
  for (const std::string& args :
       {"run --sim red --seed -1 --out " + out, "run --sim red --duration -5 --out " + out,
        "bench --jobs -1 --out " + out, "run --sim red --threads 0 --out " + out}) {
    const auto r = test::run_tiro(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_TRUE(r.output.find("--seed") != std::string::npos ||
                r.output.find("--duration") != std::string::npos ||
                r.output.find("--jobs") != std::string::npos ||
                r.output.find("--threads") != std::string::npos)
        << args << "\n"
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "x" / "summary.json")) << args << ": it ran";
  }
  std::ofstream(dir / "gt.txt") << "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n";
  const auto gt = (dir / "gt.txt").string();
  auto r = test::run_tiro("eval --gt " + gt + " --est " + gt + " --max-diff -1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--max-diff"), std::string::npos) << r.output;
  r = test::run_tiro("eval --gt " + gt + " --est " + dir.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--est"), std::string::npos) << r.output;
}

namespace {
bool warned(const cli::RunSummary& s, const std::string& fragment) {
  for (const auto& w : s.warnings)
    if (w.find(fragment) != std::string::npos) return true;
  return false;
}

const StampedPose& pose_near(const Trajectory& traj, double t_s) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t_s,
                             [](const StampedPose& p, double t) { return p.t_s < t; });
  if (it == traj.end()) return traj.back();
  if (it != traj.begin() && t_s - std::prev(it)->t_s < it->t_s - t_s) --it;
  return *it;
}

// Horizontal displacement from t0 to t1, in the frame of the heading at t0: comparable between
// the estimate and the ground truth whatever their world frames.
Eigen::Vector2d displacement_2d(const Trajectory& traj, double t0_s, double t1_s) {
  const auto& a = pose_near(traj, t0_s);
  const auto& b = pose_near(traj, t1_s);
  const Eigen::Vector3d d = b.T_world_body.translation() - a.T_world_body.translation();
  const double yaw = heading_of(a.T_world_body.linear());
  return Eigen::Rotation2Dd(-yaw) * Eigen::Vector2d(d.x(), d.y());
}

Trajectory estimate_of(const std::string& run_name) {
  const auto dir = test::temp_dir_path(run_name);
  return io::read_trajectory((dir / "trajectory.tum").string(), io::TrajectoryFormat::kTum);
}

double displacement_error_m(const std::string& run_name, double t0_s, double t1_s) {
  return (displacement_2d(estimate_of(run_name), t0_s, t1_s) -
          displacement_2d(*quarry().ground_truth(), t0_s, t1_s))
      .norm();
}

// RMS tilt error over [t0, t1]: the angle between the estimated and the true world up axis in
// the body frame (tilt_between on the body-from-world rotations), whatever the yaw between the
// two world frames (both are gravity-aligned). NaN, so that no bound passes, if no pose is there.
double tilt_error_rms_deg(const std::string& run_name, double t0_s, double t1_s) {
  const Trajectory est = estimate_of(run_name);
  const Trajectory gt = *quarry().ground_truth();
  double sum = 0;
  int n = 0;
  for (const auto& p : est) {
    if (p.t_s < t0_s || p.t_s > t1_s) continue;
    const double e = rad2deg(tilt_between(p.T_world_body.linear().transpose(),
                                          pose_near(gt, p.t_s).T_world_body.linear().transpose()));
    sum += e * e;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
}

// Mean heading error (estimate minus truth) over [t0, t1], deg. Only differences of it mean
// anything: the two world frames differ by a constant yaw.
double mean_heading_error_deg(const std::string& run_name, double t0_s, double t1_s) {
  const Trajectory gt = *quarry().ground_truth();
  double sum = 0;
  int n = 0;
  for (const auto& p : estimate_of(run_name)) {
    if (p.t_s < t0_s || p.t_s > t1_s) continue;
    sum += rad2deg(wrap_angle(heading_of(p.T_world_body.linear()) -
                              heading_of(pose_near(gt, p.t_s).T_world_body.linear())));
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

// Horizontal distance between two runs' estimates at the first's last pose. Runs of one
// configuration on one session that differ only by a fault share their world frame, and their
// trajectories are one up to the fault: the distance is what the fault did.
double separation_at_end_m(const std::string& faulty_run, const std::string& clean_run) {
  const Trajectory faulty = estimate_of(faulty_run), clean = estimate_of(clean_run);
  if (faulty.empty() || clean.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto& a = faulty.back();
  const Eigen::Vector3d d =
      a.T_world_body.translation() - pose_near(clean, a.t_s).T_world_body.translation();
  return d.head<2>().norm();
}

// Horizontal distance the ground truth drives after t_s.
double distance_after_m(double t_s) {
  const Trajectory gt = *quarry().ground_truth();
  double sum_m = 0;
  for (std::size_t k = 1; k < gt.size(); ++k)
    if (gt[k - 1].t_s >= t_s)
      sum_m += (gt[k].T_world_body.translation() - gt[k - 1].T_world_body.translation())
                   .head<2>()
                   .norm();
  return sum_m;
}

// The start of the 2 s with the largest mean |rate| between 20 s and 80 s of the quarry run:
// the foot of the descent, 43.9-45.9 s, where the pitch goes from 26 to 0 deg.
std::int64_t hardest_turn_us(const std::vector<ImuSample>& imu) {
  const std::int64_t t_start = imu.front().t_us;
  std::int64_t from_us = 0;
  double best = -1;
  for (std::size_t i = 0; i < imu.size(); i += 20) {
    const std::int64_t t = imu[i].t_us - t_start;
    if (t < 20'000'000 || t > 80'000'000) continue;
    double sum = 0;
    for (std::size_t k = i; k < imu.size() && imu[k].t_us < imu[i].t_us + 2'000'000; ++k)
      sum += imu[k].gyro_rad_s.norm();
    if (sum > best) best = sum, from_us = imu[i].t_us;
  }
  return from_us;
}
}  // namespace

TEST(Reliability, TwoSecondImuGapIsReportedAndDoesNotDiverge) {
  const auto clean = run(quarry(), "gap_clean");
  const auto imu = quarry().imu();
  const std::int64_t t_start = imu.front().t_us;
  // A 2 s gap 40 s in (on the 27 deg descent): the issue's bound, 1.5x the clean run.
  FaultySource src(quarry());
  src.keep_imu = [&](std::int64_t t) {
    return t < t_start + 40'000'000 || t > t_start + 42'000'000;
  };
  const auto gap = run(src, "gap");
  EXPECT_TRUE(warned(gap, "IMU gap of 2.0")) << (gap.warnings.empty() ? "" : gap.warnings[0]);
  ASSERT_TRUE(gap.eval2d && clean.eval2d);
  std::printf("KITTI t_err 2-D: clean %.2f %%, 2 s IMU gap at 40 s %.2f %%\n", t_err_2d(clean),
              t_err_2d(gap));
  EXPECT_LE(t_err_2d(gap), 1.5 * t_err_2d(clean));

  // The hardest case: the gap where the vehicle turns hardest (largest mean |rate| over 2 s
  // between 20 s and 80 s; it is the foot of the descent, 43.9-45.9 s, where the pitch goes
  // from 26 to 0 deg). The bridge misses the pitch-up: 20 deg of pitch and 10 of roll error
  // after it. With madgwick_beta 0.002 and no recovery that error stayed for minutes (3.46 %
  // against 1.72 % clean); with a recovery gain of 0.1 rad/s it was gone within 4 s (2.86 %); with
  // the tilt reset at the recovery test and imu.gap_prior_translation, within 0.3 s, and the
  // displacement over the gap is half as wrong (3.12 %; 3.04 % with the recovery gain, 3.17 %
  // before the along-track window restarted after the carried scans; over 18 gaps in 3 seeds the
  // median went 1.43 -> 1.23 %, docs/benchmark.md session 15). But the heading stayed 3.4 deg off
  // (below); with imu.gap_heading_from_map 0.69 %, 0.50 % with its translation prior loosened
  // (imu.gap_heading_translation_sigma_m). Earlier, before the acceleration-compensated, low-passed
  // attitude: 4.14 % against 2.69 % clean.
  // Asserted since session 36: the gap's own damage, the distance between the gapped and the
  // clean run at the end (the two are one run up to the gap), against the distance driven after
  // the gap (71 m). The ratio of KITTI errors asked for at 40 s measured here mostly on which side
  // of the clean run's error the damage fell: the previous default (guard off) ended 1.62 m from
  // its clean run and 0.35 % against 1.37 % clean, the damage pointing back to the truth; the
  // transition guard 2.36 m and 2.49 % against 0.96 % (docs/benchmark.md, session 35). Over
  // seven starts 43.5-44.3 s the damage's median is 1.70 m without the guard and 2.36 m with
  // it, worst 5.16 and 5.96 m at 43.5 s. The bound, 4 % of the distance after the gap (2.8 m),
  // is above the guard's measured 3.3 %.
  const std::int64_t gap_from = hardest_turn_us(imu);
  FaultySource turn(quarry());
  turn.keep_imu = [&](std::int64_t t) { return t < gap_from || t > gap_from + 2'000'000; };
  const auto widened = run(turn, "gap_turn");
  const auto held = run(turn, "gap_held", false, "imu:\n  gap_yaw_sigma_deg_per_s: 0.01\n");
  const double damage_m = separation_at_end_m("gap_turn", "gap_clean");
  const double after_m = distance_after_m(gap_from * 1e-6 + 2.0);
  std::printf(
      "gap in the turn at %.1f s: %.2f %% (without the widened yaw prior %.2f %%); %.2f m from "
      "the clean run at the end, %.0f m driven after the gap\n",
      (gap_from - t_start) * 1e-6, t_err_2d(widened), t_err_2d(held), damage_m, after_m);
  EXPECT_GT(after_m, 50.0);
  EXPECT_LE(damage_m, 0.04 * after_m);
  EXPECT_LE(t_err_2d(held), 4.0 * t_err_2d(clean));

  // imu.gap_prior_translation: over the gap the scans take the velocity from before it, not
  // the registrations made with the bridged attitude (20 deg of pitch error here).
  run(turn, "gap_registered", false, "imu:\n  gap_prior_translation: false\n");
  const double over_from_s = gap_from * 1e-6 - 0.25, over_to_s = gap_from * 1e-6 + 2.5;
  const double carried_m = displacement_error_m("gap_turn", over_from_s, over_to_s);
  const double registered_m = displacement_error_m("gap_registered", over_from_s, over_to_s);
  std::printf("displacement error over the gap: %.2f m carried, %.2f m registered\n", carried_m,
              registered_m);
  EXPECT_LT(carried_m, 0.6 * registered_m);

  // After the gap: the tilt before it, and over the 2-25 s after it. The along-track
  // acceleration the attitude removes from the accelerometer once took its difference across
  // the carried positions and the first registered ones (1.3-1.4 m/s^2 at the switch, during
  // the recovery gain): 3.30 deg then, 1.96 deg with the window restarted after them. The gain
  // still followed the jumpy along-track acceleration of the first registrations (pitch error
  // swinging to -7 deg, then 2 deg left for 20 s); imu.recovery_average_s's running mean: 1.04,
  // and 0.50 with imu.gap_heading_from_map.
  const double gap_end_s = gap_from * 1e-6 + 2.0;
  const double before_deg = tilt_error_rms_deg("gap_turn", gap_from * 1e-6 - 4, gap_from * 1e-6);
  const double after_deg = tilt_error_rms_deg("gap_turn", gap_end_s + 2, gap_end_s + 25);
  std::printf("tilt error rms: %.2f deg over the 4 s before the gap, %.2f deg 2-25 s after it\n",
              before_deg, after_deg);
  EXPECT_LT(before_deg, 0.5);
  EXPECT_LT(after_deg, 1.4);

  // The heading it leaves. The scans over the gap (levelled with 20 deg of pitch error) and the
  // tilt reset turned it by 3.3 deg, and the submaps those scans started kept that to the end of
  // the run. With imu.gap_heading_from_map their inserts are undone and the first scan after the
  // gap takes its heading from the map from before it: -1.26 deg, -0.73 deg with the loosened
  // translation prior (next test).
  const double heading_deg =
      mean_heading_error_deg("gap_turn", gap_end_s + 10, gap_end_s + 40) -
      mean_heading_error_deg("gap_turn", gap_from * 1e-6 - 4, gap_from * 1e-6);
  run(turn, "gap_no_map", false, "imu:\n  gap_heading_from_map: false\n");
  const double heading_off_deg =
      mean_heading_error_deg("gap_no_map", gap_end_s + 10, gap_end_s + 40) -
      mean_heading_error_deg("gap_no_map", gap_from * 1e-6 - 4, gap_from * 1e-6);
  std::printf("heading turned by the gap: %.2f deg (%.2f deg without gap_heading_from_map)\n",
              heading_deg, heading_off_deg);
  EXPECT_TRUE(warned(widened, "the submaps built over it were undone"));
  EXPECT_LT(std::abs(heading_deg), 2.0);
  EXPECT_LT(std::abs(heading_deg), 0.6 * std::abs(heading_off_deg));
}

TEST(Reliability, HeadingRegisteredAfterATiltResetIsNotTurnedByItsPriorsOffset) {
  // imu.gap_heading_translation_sigma_m: after the foot gap's tilt reset the first scan registers
  // to a submap tens of metres back for its heading only. Held to the one-sweep translation
  // prior (icp.prior_sigma_m, 0.1 m), it turned the scan to absorb the offset the carry over the
  // gap left in its prior: the heading came out 1.4-1.6x as far off the other way, or the
  // registration diverged. One start of the gap decides little (which basin it lands in depends
  // on centimetres of prior), so three are taken: the hardest turn and 0.1 s either side.
  const auto imu = quarry().imu();
  const std::int64_t from_us = hardest_turn_us(imu);
  std::vector<double> loose_deg, held_deg;
  for (int k = -1; k <= 1; ++k) {
    const std::int64_t gap_us = from_us + k * 100'000;
    FaultySource src(quarry());
    src.keep_imu = [&](std::int64_t t) { return t < gap_us || t > gap_us + 2'000'000; };
    const double gap_s = gap_us * 1e-6;
    const auto turned_deg = [&](const std::string& name) {
      return std::abs(mean_heading_error_deg(name, gap_s + 12, gap_s + 42) -
                      mean_heading_error_deg(name, gap_s - 4, gap_s));
    };
    const std::string loose = "reset_loose_" + std::to_string(k + 1);
    const std::string held = "reset_held_" + std::to_string(k + 1);
    const auto r = run(src, loose);
    EXPECT_TRUE(warned(r, "the submaps built over it were undone")) << loose;
    run(src, held, false, "imu:\n  gap_heading_translation_sigma_m: 0.1\n");
    loose_deg.push_back(turned_deg(loose));
    held_deg.push_back(turned_deg(held));
    std::printf("gap at %.1f s: heading turned by %.2f deg (%.2f deg with a 0.1 m prior)\n",
                gap_s - imu.front().t_us * 1e-6, loose_deg.back(), held_deg.back());
  }
  std::sort(loose_deg.begin(), loose_deg.end());
  std::sort(held_deg.begin(), held_deg.end());
  EXPECT_LT(loose_deg[1], 1.5);
  EXPECT_LT(loose_deg[1], 0.6 * held_deg[1]);
}

TEST(Reliability, SessionThatStartsWhileMovingIsDetectedAndDoesNotDiverge) {
  // The moving start is held to the clean run without the transition guard: the guard stands
  // aside while the gyro bias is unknown (until the first rest after a moving start, none in
  // these 120 s), so the guarded clean run's gain is one the moving start cannot have. Measured
  // from 12 s on: clean 1.28 % unguarded (0.99 % guarded), moving start 1.75 %.
  const auto clean = run(quarry(), "moving_clean", false, "imu: {transition_tilt_deg: 0}\n");
  FaultySource src(quarry());
  // The recording starts 12 s in, when the vehicle has left its 10 s rest.
  const std::int64_t t_cut = quarry().imu().front().t_us + 12'000'000;
  src.keep_imu = [&](std::int64_t t) { return t >= t_cut; };
  while (quarry().scan_start_s(src.first_scan) < 12.0) ++src.first_scan;
  const auto moving = run(src, "moving");
  EXPECT_TRUE(warned(moving, "was not at rest at the start")) << moving.warnings.size();
  ASSERT_TRUE(moving.eval2d && clean.eval2d);
  // Compared on the same stretch of road: the clean run's poses from the cut on, evaluated the
  // same way (the clean run's first 12 s are a rest and an easy start the moving one never has).
  const auto clean_dir = test::temp_dir_path("moving_clean");
  Trajectory clean_after_cut;
  for (const auto& p :
       io::read_trajectory((clean_dir / "trajectory.tum").string(), io::TrajectoryFormat::kTum))
    if (p.t_s >= t_cut * 1e-6) clean_after_cut.push_back(p);
  const double clean_same_stretch =
      cli::evaluate_run(*quarry().ground_truth(), clean_after_cut, true).kitti.t_err_pct;
  std::printf("KITTI t_err 2-D: clean %.2f %% (from 12 s on: %.2f %%), moving start %.2f %%\n",
              t_err_2d(clean), clean_same_stretch, t_err_2d(moving));
  EXPECT_LE(t_err_2d(moving), 1.5 * clean_same_stretch);
}

TEST(ImuTimeOffset, AKnownOffsetGivesTheTrajectoryOfSynchronisedClocks) {
  // The IMU's stamps 60 ms late against the radar's (the independent world's --imu-offset-ms
  // 60), over the winter quarry's static start and 26 deg descent. Told the offset, tiro must
  // feed and use every sample as if the clocks agreed: the same trajectory to the last digit.
  const auto trajectory = [](const std::string& name) {
    std::ifstream f(test::temp_dir_path(name) / "trajectory.tum");
    return std::string((std::istreambuf_iterator<char>(f)), {});
  };
  FaultySource synchronised(quarry()), late(quarry());
  late.imu_late_us = 60000;
  const auto base = run(synchronised, "offset_sync");
  const auto told = run(late, "offset_told", false, "imu: {time_offset_ms: 60}\n");
  const auto untold = run(late, "offset_untold");
  ASSERT_TRUE(base.error.empty() && told.error.empty() && untold.error.empty());
  const std::string a = trajectory("offset_sync");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, trajectory("offset_told"));
  // And the offset matters: untold, the attitude and the deskew run 60 ms behind.
  EXPECT_NE(a, trajectory("offset_untold"));
  std::printf("KITTI 2-D: %.3f %% synchronised, %.3f %% told, %.3f %% untold\n", t_err_2d(base),
              t_err_2d(told), t_err_2d(untold));
  // Within the run, untold, the heading innovations follow the gyro's changes of turn rate.
  std::printf("imu clock correlation: %+.3f synchronised, %+.3f untold, over %d scans\n",
              base.imu_clock_correlation, untold.imu_clock_correlation, untold.imu_clock_pairs);
  // Measured -0.11 and +0.16 (the descent has few turns; 0.27-0.50 on longer runs with 50 ms).
  EXPECT_LT(std::abs(base.imu_clock_correlation), cli::ImuClockCheck::kWarnCorrelation);
  EXPECT_GT(untold.imu_clock_correlation - base.imu_clock_correlation, 0.2);
}

TEST(ImuTimeOffset, AnOffsetBeyondASecondIsRejectedByName) {
  FaultySource src(quarry());
  const auto msg =
      test::error_of([&] { run(src, "offset_bad", false, "imu: {time_offset_ms: 1500}\n"); });
  EXPECT_NE(msg.find("imu.time_offset_ms"), std::string::npos) << msg;
}
