#include "tiro/core/imu_orientation.hpp"

#include <algorithm>
#include <cmath>

namespace tiro {

void MadgwickFilter::update(const Eigen::Vector3d& g, const Eigen::Vector3d& a_in, double dt) {
  double q0 = q_.w(), q1 = q_.x(), q2 = q_.y(), q3 = q_.z();
  // Rate of change of quaternion from gyroscope.
  double qDot1 = 0.5 * (-q1 * g.x() - q2 * g.y() - q3 * g.z());
  double qDot2 = 0.5 * (q0 * g.x() + q2 * g.z() - q3 * g.y());
  double qDot3 = 0.5 * (q0 * g.y() - q1 * g.z() + q3 * g.x());
  double qDot4 = 0.5 * (q0 * g.z() + q1 * g.y() - q2 * g.x());
  const double an = a_in.norm();
  if (an > 0.0) {
    const double ax = a_in.x() / an, ay = a_in.y() / an, az = a_in.z() / an;
    // Gradient of the objective (gravity direction mismatch), as in Madgwick's report.
    const double _2q0 = 2 * q0, _2q1 = 2 * q1, _2q2 = 2 * q2, _2q3 = 2 * q3;
    const double _4q0 = 4 * q0, _4q1 = 4 * q1, _4q2 = 4 * q2, _8q1 = 8 * q1, _8q2 = 8 * q2;
    const double q0q0 = q0 * q0, q1q1 = q1 * q1, q2q2 = q2 * q2, q3q3 = q3 * q3;
    double s0 = _4q0 * q2q2 + _2q2 * ax + _4q0 * q1q1 - _2q1 * ay;
    double s1 = _4q1 * q3q3 - _2q3 * ax + 4 * q0q0 * q1 - _2q0 * ay - _4q1 + _8q1 * q1q1 +
                _8q1 * q2q2 + _4q1 * az;
    double s2 = 4 * q0q0 * q2 + _2q0 * ax + _4q2 * q3q3 - _2q3 * ay - _4q2 + _8q2 * q1q1 +
                _8q2 * q2q2 + _4q2 * az;
    double s3 = 4 * q1q1 * q3 - _2q1 * ax + 4 * q2q2 * q3 - _2q2 * ay;
    const double sn = std::sqrt(s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3);
    if (sn > 0.0) {
      s0 /= sn;
      s1 /= sn;
      s2 /= sn;
      s3 /= sn;
      qDot1 -= beta_ * s0;
      qDot2 -= beta_ * s1;
      qDot3 -= beta_ * s2;
      qDot4 -= beta_ * s3;
    }
  }
  q0 += qDot1 * dt;
  q1 += qDot2 * dt;
  q2 += qDot3 * dt;
  q3 += qDot4 * dt;
  q_ = Eigen::Quaterniond(q0, q1, q2, q3).normalized();
}

Eigen::Vector3d gravity_reference(const Eigen::Vector3d& accel_m_s2,
                                  const Eigen::Vector3d& gyro_rad_s,
                                  const Eigen::Vector3d& velocity_imu_m_s) {
  // Specific force = a - g, and a body moving at a constant body-frame velocity v while
  // rotating at w accelerates by w x v.
  return accel_m_s2 - gyro_rad_s.cross(velocity_imu_m_s);
}

Eigen::Vector3d along_track_acceleration(const Eigen::Vector3d& v1_m_s,
                                         const Eigen::Vector3d& v2_m_s, double dt_s) {
  const double speed2 = v2_m_s.norm();
  if (dt_s <= 0 || speed2 <= 0) return Eigen::Vector3d::Zero();
  return (speed2 - v1_m_s.norm()) / dt_s * (v2_m_s / speed2);
}

Eigen::Quaterniond tilt_from_accel(const Eigen::Vector3d& accel) {
  const Eigen::Vector3d a = accel.normalized();
  const double roll = std::atan2(a.y(), a.z());
  const double pitch = std::atan2(-a.x(), std::sqrt(a.y() * a.y() + a.z() * a.z()));
  return Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

StaticWindowEstimate estimate_static_window(const std::vector<ImuSample>& samples,
                                            double window_s) {
  StaticWindowEstimate e;
  if (samples.empty()) return e;
  const std::int64_t end = samples.front().t_us + static_cast<std::int64_t>(window_s * 1e6);
  Eigen::Vector3d sum_g = Eigen::Vector3d::Zero(), sum_gg = Eigen::Vector3d::Zero(),
                  sum_a = Eigen::Vector3d::Zero(), sum_aa = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    if (s.t_us > end && e.samples > 0) break;
    sum_g += s.gyro_rad_s;
    sum_gg += s.gyro_rad_s.cwiseProduct(s.gyro_rad_s);
    sum_a += s.accel_m_s2;
    sum_aa += s.accel_m_s2.cwiseProduct(s.accel_m_s2);
    ++e.samples;
  }
  e.gyro_bias_rad_s = sum_g / e.samples;
  e.mean_accel_m_s2 = sum_a / e.samples;
  const Eigen::Vector3d var =
      sum_gg / e.samples - e.gyro_bias_rad_s.cwiseProduct(e.gyro_bias_rad_s);
  e.gyro_std_rad_s = std::sqrt(std::max(0.0, var.maxCoeff()));
  const Eigen::Vector3d var_a =
      sum_aa / e.samples - e.mean_accel_m_s2.cwiseProduct(e.mean_accel_m_s2);
  e.accel_std_m_s2 = std::sqrt(std::max(0.0, var_a.maxCoeff()));
  return e;
}

void OrientationBuffer::push(std::int64_t t_us, const Eigen::Quaterniond& q) {
  if (!samples_.empty() && t_us <= samples_.back().first) return;
  samples_.emplace_back(t_us, q);
  while (samples_.size() > 2 && samples_.front().first < t_us - history_us_) samples_.pop_front();
}

std::optional<Eigen::Quaterniond> OrientationBuffer::at(std::int64_t t_us) const {
  if (samples_.empty()) return std::nullopt;
  if (t_us <= samples_.front().first) return samples_.front().second;
  if (t_us >= samples_.back().first) return samples_.back().second;
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t_us,
                                   [](const auto& s, std::int64_t t) { return s.first < t; });
  const auto& hi = *it;
  const auto& lo = *(it - 1);
  const double f = double(t_us - lo.first) / double(hi.first - lo.first);
  return lo.second.slerp(f, hi.second);
}

}  // namespace tiro
