// Small rotation helpers used across the estimator.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace tiro {

inline double deg2rad(double d) { return d * std::numbers::pi / 180.0; }
inline double rad2deg(double r) { return r * 180.0 / std::numbers::pi; }
inline double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

inline Eigen::Matrix3d rot_z(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Rotation angle of a 2-D rigid transform, radians.
inline double angle_of(const Eigen::Isometry2d& T) {
  return std::atan2(T.linear()(1, 0), T.linear()(0, 0));
}

/// A 2-D radar-only estimate (radar pose in the plane of the first radar frame, world = body
/// frame at the start) as a 6-DoF body pose with zero roll and pitch:
/// T_world_base = T_base_radar * T_r0_r * T_radar_base.
inline Eigen::Isometry3d planar_radar_to_body(const Eigen::Isometry2d& T_r0_r,
                                              const Eigen::Isometry3d& T_base_radar) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rot_z(angle_of(T_r0_r));
  T.translation() << T_r0_r.translation(), 0.0;
  return T_base_radar * T * T_base_radar.inverse();
}

/// Heading of a frame in the world: yaw of the world-frame direction of its x axis.
inline double heading_of(const Eigen::Matrix3d& R_world_frame) {
  return std::atan2(R_world_frame(1, 0), R_world_frame(0, 0));
}

/// Angle between the z axes of two frames: the roll/pitch part of their relative rotation,
/// independent of yaw (the "tilt difference" of the submap lookup).
inline double tilt_between(const Eigen::Matrix3d& R_world_a, const Eigen::Matrix3d& R_world_b) {
  const double c = std::clamp(R_world_a.col(2).dot(R_world_b.col(2)), -1.0, 1.0);
  return std::acos(c);
}

/// ZYX Euler angles of a world-from-body rotation: roll (x), pitch (y), yaw (z).
inline Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

inline Eigen::Matrix3d from_roll_pitch_yaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace tiro
