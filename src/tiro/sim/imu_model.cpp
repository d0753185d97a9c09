#include "tiro/sim/imu_model.hpp"

#include <cmath>
#include <random>

namespace tiro::sim {

std::vector<ImuSample> simulate_imu(const GroundTruth& gt, const Eigen::Isometry3d& T_base_imu,
                                    const ImuNoiseConfig& nc, std::uint64_t seed,
                                    std::int64_t t0_us) {
  const std::size_t m = gt.t_s.size();
  const double dt = 1.0 / gt.rate_hz;
  std::vector<Eigen::Vector3d> p(m);
  std::vector<Eigen::Matrix3d> R(m);
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Matrix3d Rb = gt.orientation[k].toRotationMatrix();
    R[k] = Rb * T_base_imu.linear();
    p[k] = gt.position[k] + Rb * T_base_imu.translation();
  }
  std::mt19937_64 rng(seed ^ 0x1A2B3C4D5E6FULL);
  std::normal_distribution<double> N(0, 1);
  auto nvec = [&] { return Eigen::Vector3d(N(rng), N(rng), N(rng)); };
  Eigen::Vector3d bg = nc.enabled ? Eigen::Vector3d(nvec() * nc.gyro_turn_on_bias_std_rad_s)
                                  : Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = nc.enabled ? Eigen::Vector3d(nvec() * nc.accel_turn_on_bias_std_m_s2)
                                  : Eigen::Vector3d::Zero();
  const double sg = nc.gyro_noise_density / std::sqrt(dt),
               sa = nc.accel_noise_density / std::sqrt(dt);
  const double sbg = nc.gyro_random_walk * std::sqrt(dt),
               sba = nc.accel_random_walk * std::sqrt(dt);
  std::vector<ImuSample> out(m);
  for (std::size_t k = 0; k < m; ++k) {
    ImuSample& s = out[k];
    s.t_us = t0_us + std::llround(gt.t_s[k] * 1e6) + std::llround(nc.time_offset_ms * 1e3);
    // Body rate over the interval ending at this sample (what a filter integrates up to t_k).
    if (k > 0) {
      const Eigen::AngleAxisd aa(R[k - 1].transpose() * R[k]);
      s.gyro_rad_s = aa.axis() * aa.angle() / dt;
    }
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == m ? m - 1 : k + 1;
    const Eigen::Vector3d acc = (b - a == 2) ? Eigen::Vector3d((p[b] - 2 * p[k] + p[a]) / (dt * dt))
                                             : Eigen::Vector3d::Zero();
    s.accel_m_s2 = R[k].transpose() * (acc + Eigen::Vector3d(0, 0, kGravity_m_s2));
    if (nc.enabled) {
      bg += nvec() * sbg;
      ba += nvec() * sba;
      s.gyro_rad_s += bg + nvec() * sg;
      s.accel_m_s2 += ba + nvec() * sa;
    }
  }
  return out;
}

}  // namespace tiro::sim
