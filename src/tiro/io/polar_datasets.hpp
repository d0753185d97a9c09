// Boreas and Oxford Radar RobotCar sequences as SequenceSources. Both are radar-only here: their
// radar folders carry no IMU that tiro reads, so a run on them falls back to the radar-only
// method (pipeline.cpp says so in the summary).
//
// Boreas (pyboreas layout):
//   <seq>/radar/<t_us>.png            3360 bins, named by the MIDDLE azimuth's time
//   <seq>/calib/T_applanix_lidar.txt  4x4, pose of the lidar in the applanix frame
//   <seq>/calib/T_radar_lidar.txt     4x4, pose of the lidar in the radar frame
//   <seq>/applanix/radar_poses.csv    ground truth (optional): t_us, x, y, z, vx, vy, vz, roll,
//                                     pitch, heading, wz, wy, wx: T_enu_radar, rotation
//                                     Rz(heading) Ry(pitch) Rx(roll)
//   The base frame is the applanix frame (z up); ground truth is moved to it.
// Oxford:
//   <seq>/radar/<t_us>.png            3768 bins of 0.0432 m
//   <seq>/radar.timestamps            optional: "t_us valid" per line, the scan list when present
//   <seq>/gt/radar_odometry.csv       ground truth (optional): source_timestamp,
//                                     destination_timestamp, x, y, z, roll, pitch, yaw, ... each
//                                     row the pose of the source (later) scan in the destination
//                                     (earlier) one; chained from identity as the Oxford SDK does.
//   No extrinsics ship with the radar folder: the radar frame is taken as FoMo's (z down, so the
//   encoder turns clockwise seen from above) on a z-up base frame, and the chained ground truth is
//   read as the radar frame's motion. This is an assumption, not checked on real Oxford data.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tiro/io/polar_png.hpp"
#include "tiro/io/sequence_source.hpp"

namespace tiro::io {

class BoreasSource : public SequenceSource {
 public:
  /// Lists radar/ and reads calib/. Throws InputError naming the missing or bad file.
  explicit BoreasSource(const std::string& dir);
  std::string name() const override;
  std::size_t num_scans() const override { return scans_.size(); }
  PolarScan scan(std::size_t i) const override;
  std::vector<ImuSample> imu() const override { return {}; }
  bool has_imu() const override { return false; }
  FrameTree calibration() const override { return calib_; }
  std::optional<Trajectory> ground_truth() const override;

 private:
  std::string root_;
  std::vector<std::pair<std::int64_t, std::string>> scans_;
  FrameTree calib_;
};

class OxfordSource : public SequenceSource {
 public:
  explicit OxfordSource(const std::string& dir);
  std::string name() const override;
  std::size_t num_scans() const override { return scans_.size(); }
  PolarScan scan(std::size_t i) const override;
  std::vector<ImuSample> imu() const override { return {}; }
  bool has_imu() const override { return false; }
  FrameTree calibration() const override;
  std::optional<Trajectory> ground_truth() const override;

 private:
  std::string root_;
  std::vector<std::pair<std::int64_t, std::string>> scans_;
};

/// Reads a 4x4 homogeneous transform written as four rows of four numbers (pyboreas calib/).
/// Throws InputError if it is not 4x4, its last row is not 0 0 0 1, or its rotation is not one.
Eigen::Isometry3d read_matrix4_txt(const std::string& path);
/// applanix/radar_poses.csv as T_enu_base (T_enu_radar * T_radar_base), stamped by its first
/// column (microseconds). Throws InputError naming the file and line.
Trajectory read_boreas_radar_poses(const std::string& path, const Eigen::Isometry3d& T_radar_base);
/// gt/radar_odometry.csv chained from identity at the first destination_timestamp, as base poses.
Trajectory read_oxford_radar_odometry(const std::string& path,
                                      const Eigen::Isometry3d& T_base_radar);

}  // namespace tiro::io
