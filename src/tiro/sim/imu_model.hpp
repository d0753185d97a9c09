// IMU consistent with the ground truth (gyro = body rates, accel = specific force including
// gravity, both at the IMU's own mounting), plus VN-100 noise and bias random walk.
#pragma once

#include <cstdint>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/sim/vehicle.hpp"

namespace tiro::sim {

struct ImuNoiseConfig {
  bool enabled = true;
  // fixtures/fomo/kalibr-vectornav.yaml (Allan deviation of the real VN-100).
  double gyro_noise_density = 6.170024194584988e-05;    ///< rad/s/sqrt(Hz)
  double gyro_random_walk = 1.2754866476100412e-06;     ///< rad/s^2/sqrt(Hz)
  double accel_noise_density = 1.4475547298752243e-03;  ///< m/s^2/sqrt(Hz)
  double accel_random_walk = 1.743080431796351e-05;     ///< m/s^3/sqrt(Hz)
  /// Constant turn-on bias per run (std per axis). VN-100 class: ~0.1 deg/s gyro, ~20 mg accel.
  double gyro_turn_on_bias_std_rad_s = 0.002;
  double accel_turn_on_bias_std_m_s2 = 0.02;
  /// Added to every stamp, ms: the IMU's clock running late against the radar's (the independent
  /// world's --imu-offset-ms; tiro's imu.time_offset_ms undoes it). Default 0. -1000..1000.
  double time_offset_ms = 0.0;
};

constexpr double kGravity_m_s2 = 9.80665;

/// One sample per ground-truth sample (same rate). T_base_imu: IMU pose in base_link.
std::vector<ImuSample> simulate_imu(const GroundTruth& gt, const Eigen::Isometry3d& T_base_imu,
                                    const ImuNoiseConfig& noise, std::uint64_t seed,
                                    std::int64_t t0_us);

}  // namespace tiro::sim
