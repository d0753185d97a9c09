// The simulator as a sequence source: a scenario's world, vehicle ground truth, IMU log and
// radar scans rendered on demand (nothing touches disk unless write_session is called).
#pragma once

#include <memory>
#include <string>

#include "tiro/io/sequence_source.hpp"
#include "tiro/sim/imu_model.hpp"
#include "tiro/sim/radar_model.hpp"
#include "tiro/sim/scenario.hpp"
#include "tiro/sim/vehicle.hpp"

namespace tiro::sim {

struct SimulatorConfig {
  ScenarioConfig scenario;
  RadarModelConfig radar;
  ImuNoiseConfig imu;
  double imu_rate_hz = 200;
  std::int64_t start_time_us = 1736000000000000LL;  ///< unix time of t = 0 (a January 2025 day)
  double max_duration_s = 0;  ///< 0 = the whole path; otherwise stop after this time
  /// 0 = the whole path; otherwise stop once the vehicle has driven this far (horizontally), so
  /// that a cut run has its 100 m scoring segments whatever speed the simulated driver chose.
  double max_distance_m = 0;
};

/// The simulated vehicle's extrinsics, shaped like FoMo's tree: base_link -> robosense (yaw 180),
/// robosense -> navtech (z-down radar), robosense -> vectornav (a rotated, offset IMU).
io::FrameTree simulated_calibration();

class Simulator : public io::SequenceSource {
 public:
  explicit Simulator(SimulatorConfig cfg);
  std::string name() const override;
  std::size_t num_scans() const override { return num_scans_; }
  PolarScan scan(std::size_t i) const override;
  std::vector<ImuSample> imu() const override { return imu_; }
  /// As calib/transforms.json gives it back (the rendering uses the exact tree), so a streamed
  /// run and a run on the written folder are bit-identical.
  io::FrameTree calibration() const override { return io::as_stored(calib_); }
  std::optional<Trajectory> ground_truth() const override;  ///< 6-DoF at 50 Hz

  const SimulatorConfig& config() const { return cfg_; }
  const GroundTruth& truth() const { return gt_; }
  const World& world() const { return world_; }
  const Path& path() const { return path_; }
  /// Simulation time (s) of scan i's first azimuth.
  double scan_start_s(std::size_t i) const { return double(i) * scan_period_s_ + kScanPhase_s; }
  /// Ground-truth base_link pose at a unix time in microseconds.
  Eigen::Isometry3d truth_at_us(std::int64_t t_us) const;
  /// Writes a FoMo session folder (navtech/, vectornav.csv, gt.txt, calib/transforms.json) and
  /// gt_6dof.txt. progress(i, n) is called after each scan.
  void write_session(const std::string& dir,
                     const std::function<void(std::size_t, std::size_t)>& progress = {}) const;

 private:
  SimulatorConfig cfg_;
  Path path_;
  World world_;
  GroundTruth gt_;
  io::FrameTree calib_;
  Eigen::Isometry3d T_base_radar_;
  std::vector<ImuSample> imu_;
  std::unique_ptr<RadarRenderer> radar_;
  std::size_t num_scans_ = 0;
  double scan_period_s_ = 0.25;
  static constexpr double kScanPhase_s = 0.01;  ///< radar and IMU clocks are not aligned
};

}  // namespace tiro::sim
