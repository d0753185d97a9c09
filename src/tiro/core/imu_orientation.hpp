// IMU-only orientation: gyro bias from a static window, Madgwick's gradient-descent filter, and
// orientation at any instant by slerp between filter outputs.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro {

/// Madgwick (2010) IMU-only filter (no magnetometer). Quaternion q_world_imu, world z up.
/// Double precision; dt is passed per update so sensor rates are never hard-coded.
class MadgwickFilter {
 public:
  explicit MadgwickFilter(double beta, Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity())
      : beta_(beta), q_(q0) {}
  /// gyro in rad/s (bias removed), accel in any unit (normalised inside), dt in seconds.
  void update(const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel, double dt_s);
  const Eigen::Quaterniond& orientation() const { return q_; }
  void set_orientation(const Eigen::Quaterniond& q) { q_ = q; }
  /// The accelerometer's pull, rad/s: the gain may change between updates.
  void set_beta(double beta) { beta_ = beta; }

 private:
  double beta_;
  Eigen::Quaterniond q_;
};

/// The gravity part of a specific-force sample on a vehicle moving at velocity_imu_m_s (in the
/// IMU frame) while turning at gyro_rad_s: the centripetal acceleration gyro x velocity is
/// removed. At 3 m/s and 0.3 rad/s it is 0.9 m/s^2, which Madgwick would read as 5 deg of roll.
Eigen::Vector3d gravity_reference(const Eigen::Vector3d& accel_m_s2,
                                  const Eigen::Vector3d& gyro_rad_s,
                                  const Eigen::Vector3d& velocity_imu_m_s);

/// Along-track (tangential) acceleration between two mean velocities dt_s apart: the change of
/// speed, along v2. Not the projection of v2 - v1 on v2's direction: that also counts every
/// change of direction as a gain of speed (|v1| (1 - cos angle)), and registered velocities
/// jitter in direction. Over the ruts of the independent quarry that rectification read as
/// +0.5-0.9 m/s^2 at a constant 1.5 m/s and pitched Madgwick by up to 2 deg for 20 s. The
/// change of direction is the centripetal part, which gravity_reference takes from the gyro.
Eigen::Vector3d along_track_acceleration(const Eigen::Vector3d& v1_m_s,
                                         const Eigen::Vector3d& v2_m_s, double dt_s);

/// Roll and pitch (yaw 0) of the rotation that brings the measured specific force onto +z.
Eigen::Quaterniond tilt_from_accel(const Eigen::Vector3d& accel);

struct StaticWindowEstimate {
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_accel_m_s2 = Eigen::Vector3d::Zero();
  double gyro_std_rad_s = 0.0;  ///< largest per-axis std: large values mean the window moved
  double accel_std_m_s2 = 0.0;  ///< largest per-axis std of the specific force
  int samples = 0;
};
/// Mean gyro (the bias) and mean accel over samples with t < t_first + window_s.
StaticWindowEstimate estimate_static_window(const std::vector<ImuSample>& samples, double window_s);

/// Stamped orientations with slerp lookup. Keeps a bounded history.
class OrientationBuffer {
 public:
  explicit OrientationBuffer(double history_s = 10.0)
      : history_us_(static_cast<std::int64_t>(history_s * 1e6)) {}
  void push(std::int64_t t_us, const Eigen::Quaterniond& q);
  /// Slerp between the neighbours of t; clamps to the ends (callers feed IMU past each scan).
  std::optional<Eigen::Quaterniond> at(std::int64_t t_us) const;
  bool empty() const { return samples_.empty(); }
  std::int64_t latest_us() const { return samples_.empty() ? 0 : samples_.back().first; }

 private:
  std::int64_t history_us_;
  std::deque<std::pair<std::int64_t, Eigen::Quaterniond>> samples_;
};

}  // namespace tiro
