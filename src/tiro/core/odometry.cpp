#include "tiro/core/odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include "tiro/core/geometry.hpp"

namespace tiro {
namespace {

using Clock = std::chrono::steady_clock;
/// Registered speed below which the vehicle counts as at rest (bias from a later rest period).
constexpr double kRestSpeed_m_s = 0.05;
/// Largest heading innovation one scan feeds to the online gyro bias (imu.online_yaw_bias).
constexpr double kMaxBiasInnovation_rad = 0.5 * std::numbers::pi / 180.0;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The past scans from end_us back to begin_us that are outside any transition, newest first,
// each visited with the integral of f from end_us to its time (trapezoid, steps of at most 50 ms;
// time runs backwards, so the integral is minus the forward one). Returns how many were visited
// and the span from the newest to the oldest, s. The fits of positions against the attitude
// (fitted_velocity_before) and against the accelerometer (horizontal_accel_leak) share it.
template <class Scans, class Integrand, class Visit>
std::pair<int, double> visit_back_with_integral(const Scans& scans, std::int64_t end_us,
                                                std::int64_t begin_us, const Integrand& f,
                                                const Visit& visit) {
  constexpr std::int64_t kStep_us = 50'000;
  std::int64_t t_us = end_us;
  auto f_t = f(end_us);
  decltype(f_t) integral = decltype(f_t)::Zero();
  int used = 0;
  std::int64_t first_us = 0, last_us = 0;
  for (auto it = scans.rbegin(); it != scans.rend(); ++it) {
    if (it->t_us > end_us) continue;
    if (it->t_us < begin_us) break;
    while (t_us > it->t_us) {
      const std::int64_t next_us = std::max(it->t_us, t_us - kStep_us);
      const auto f_next = f(next_us);
      integral -= 0.5 * (f_t + f_next) * (double(t_us - next_us) * 1e-6);
      t_us = next_us, f_t = f_next;
    }
    if (it->in_transition) continue;
    visit(*it, integral);
    if (used++ == 0) last_us = it->t_us;
    first_us = it->t_us;
  }
  return {used, double(last_us - first_us) * 1e-6};
}

// Least squares, per world axis, of the IMU positions registered in [begin_us, end_us] (none in
// a transition) against p(t) = D(t) + x_0 + x_1 tau [+ x_2 tau^2 / 2], tau = t - end_us, D the
// double integral of dv_at (the accelerometer's velocity change) from end_us. Rows of x: the
// position at end_us, the velocity there and, with N = 3, an acceleration the accelerometer
// missed. Returns the positions used and their span, s.
template <int N, typename Scans, typename DvAt>
std::pair<int, double> fit_positions_against_accelerometer(const Scans& scans, std::int64_t end_us,
                                                           std::int64_t begin_us, const DvAt& dv_at,
                                                           Eigen::Matrix<double, N, 3>& x) {
  static_assert(N == 2 || N == 3);
  const Eigen::Vector3d dv_end = dv_at(end_us);
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 3> g = Eigen::Matrix<double, N, 3>::Zero();
  const auto used_span = visit_back_with_integral(
      scans, end_us, begin_us,
      [&](std::int64_t t_us) -> Eigen::Vector3d { return dv_at(t_us) - dv_end; },
      [&](const auto& scan, const Eigen::Vector3d& D) {
        const double tau_s = double(scan.t_us - end_us) * 1e-6;
        Eigen::Matrix<double, N, 1> j;
        j(0) = 1.0;
        j(1) = tau_s;
        if constexpr (N == 3) j(2) = 0.5 * tau_s * tau_s;
        H += j * j.transpose();
        for (int axis = 0; axis < 3; ++axis) g.col(axis) += j * (scan.p_imu_world(axis) - D(axis));
      });
  x = H.ldlt().solve(g);
  return used_span;
}

}  // namespace

const char* to_string(ScanStatus s) {
  switch (s) {
    case ScanStatus::kRegistered:
      return "registered";
    case ScanStatus::kRegistrationFailed:
      return "registration_failed";
    case ScanStatus::kNoSubmap:
      return "no_submap";
    case ScanStatus::kImuNotReady:
      return "imu_not_ready";
    case ScanStatus::kRegisteredFallback:
      return "registered_fallback";
  }
  return "?";
}

Odometry::Odometry(OdometryConfig cfg)
    : cfg_(std::move(cfg)),
      submaps_(cfg_.submaps, cfg_.icp.voxel_m),
      madgwick_(cfg_.imu.madgwick_beta) {
  if (cfg_.imu.source == OrientationSource::kNone) imu_ready_ = true;
  up_imu_ = cfg_.T_base_imu.linear().transpose() * Eigen::Vector3d::UnitZ();
}

std::int64_t Odometry::imu_time_offset_us() const {
  return static_cast<std::int64_t>(std::llround(cfg_.imu.time_offset_ms * 1000.0));
}

void Odometry::add_imu(const ImuSample& sample) {
  if (cfg_.imu.source == OrientationSource::kNone) return;
  ImuSample s = sample;
  s.t_us -= imu_time_offset_us();  // onto the radar's clock (imu.time_offset_ms)
  if (imu_ready_) {
    integrate(s);
    return;
  }
  startup_.push_back(s);
  const double span_s = double(s.t_us - startup_.front().t_us) * 1e-6;
  if (span_s >= cfg_.imu.static_window_s) {
    initialise_imu();
  } else if (span_s >= cfg_.imu.moving_start_check_s && !moving_checked_) {
    moving_checked_ = true;
    const auto est = estimate_static_window(startup_, span_s);
    if (est.gyro_std_rad_s > cfg_.imu.max_static_gyro_std_rad_s ||
        est.accel_std_m_s2 > cfg_.imu.max_static_accel_std_m_s2)
      initialise_moving(est, "the IMU says so");
  }
}

bool Odometry::radar_says_moving(const std::vector<RadarPoint>& features) {
  VoxelGrid2D grid(cfg_.icp.voxel_m);
  for (const auto& f : features) grid.add(f.p.head<2>());
  if (!rest_reference_) {
    rest_reference_ = std::make_unique<PointIndex2D>(grid.centroids());
    return false;
  }
  IcpConfig c = cfg_.icp;
  c.prior_term = false;  // the question is where the data says the scan is
  c.max_correction_m = 10.0;
  const auto source = grid.centroids();
  const auto r = register_icp_2d(source, std::vector<double>(source.size(), 1.0), *rest_reference_,
                                 Eigen::Isometry2d::Identity(), c);
  return r.success && r.T_target_source.translation().norm() > cfg_.imu.max_static_radar_motion_m;
}

void Odometry::initialise_moving(const StaticWindowEstimate& est, const char* cue) {
  rest_reference_.reset();
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "the vehicle was not at rest at the start (%s; gyro std %.4f rad/s, accel std "
                "%.3f m/s^2): no static window; gyro bias 0 until it rests for %.1f s",
                cue, est.gyro_std_rad_s, est.accel_std_m_s2, cfg_.imu.rest_window_s);
  warnings_.push_back(buf);
  madgwick_.set_orientation(tilt_from_accel(est.mean_accel_m_s2));
  bias_.setZero();
  bias_pending_ = true;
  start_yaw_bias_filter(static_bias_variance(0));
  start_imu_from_startup();
}

void Odometry::look_for_rest(const ImuSample& s) {
  // Consecutive blocks of rest_window_s: the first block at rest sets the bias. A smooth drive
  // can look quiet to the IMU, so rest also needs the registered velocity to be ~0 throughout.
  if (!have_pose_ || registered_velocity_world_.norm() > kRestSpeed_m_s) {
    rest_block_.clear();
    return;
  }
  rest_block_.push_back(s);
  const double span_s = double(s.t_us - rest_block_.front().t_us) * 1e-6;
  if (span_s < cfg_.imu.rest_window_s) return;
  const auto est = estimate_static_window(rest_block_, span_s);
  if (est.gyro_std_rad_s <= cfg_.imu.max_static_gyro_std_rad_s / 4 &&
      est.accel_std_m_s2 <= cfg_.imu.max_static_accel_std_m_s2 / 2) {
    bias_ = est.gyro_bias_rad_s;
    tilt_bias_.setZero();
    // The rest period measured the whole bias; the turn-rate term is not a bias and stays.
    start_yaw_bias_filter(static_bias_variance(span_s), /*keep_rate_term=*/true);
    bias_pending_ = false;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "gyro bias from a rest period at t = %.1f s: (%.2e, %.2e, %.2e) rad/s",
                  rest_block_.front().t_us * 1e-6, bias_.x(), bias_.y(), bias_.z());
    warnings_.push_back(buf);
  }
  rest_block_.clear();
}

void Odometry::start_yaw_bias_filter(double bias_variance, bool keep_rate_term) {
  yaw_bias_rad_s_ = 0;
  const double rate_variance = yaw_bias_cov_(1, 1);
  yaw_bias_cov_ = Eigen::Matrix2d::Zero();
  yaw_bias_cov_(0, 0) = bias_variance;
  if (keep_rate_term) {
    yaw_bias_cov_(1, 1) = rate_variance;
  } else {
    yaw_rate_error_ = 0;
    yaw_bias_cov_(1, 1) = cfg_.imu.yaw_rate_error_sigma * cfg_.imu.yaw_rate_error_sigma;
  }
}

// Variance of a gyro bias taken as the mean over span_s at rest: white noise averaged down.
// Without a rest period (span_s 0, a moving start) it is only known to be below the bound.
double Odometry::static_bias_variance(double span_s) const {
  if (span_s <= 0) return cfg_.imu.yaw_bias_max_rad_s * cfg_.imu.yaw_bias_max_rad_s / 4;
  const double nd = cfg_.imu.gyro_noise_density_rad_s_sqrt_hz;
  return nd * nd / span_s;
}

void Odometry::initialise_imu() {
  rest_reference_.reset();
  const auto est = estimate_static_window(startup_, cfg_.imu.static_window_s);
  bias_ = cfg_.imu.static_window_s > 0 ? est.gyro_bias_rad_s : Eigen::Vector3d::Zero();
  start_yaw_bias_filter(static_bias_variance(cfg_.imu.static_window_s));
  if (cfg_.imu.static_window_s > 0 && est.gyro_std_rad_s > cfg_.imu.max_static_gyro_std_rad_s)
    warnings_.push_back("static window does not look static: gyro std " +
                        std::to_string(est.gyro_std_rad_s) +
                        " rad/s; the gyro bias estimate is unreliable");
  const Eigen::Vector3d a0 =
      cfg_.imu.static_window_s > 0 ? est.mean_accel_m_s2 : startup_.front().accel_m_s2;
  madgwick_.set_orientation(tilt_from_accel(a0));
  if (cfg_.imu.static_window_s > 0) gravity_m_s2_ = est.mean_accel_m_s2.norm();
  start_imu_from_startup();
}

void Odometry::start_imu_from_startup() {
  imu_ready_ = true;
  last_imu_us_ = startup_.front().t_us;
  const Eigen::Quaterniond first = cfg_.imu.source == OrientationSource::kMadgwick
                                       ? madgwick_.orientation()
                                       : Eigen::Quaterniond::Identity();
  attitude_.push(last_imu_us_, first);
  for (std::size_t i = 1; i < startup_.size(); ++i) integrate(startup_[i]);
  startup_.clear();
  startup_.shrink_to_fit();
}

void Odometry::integrate(const ImuSample& s) {
  const double dt = double(s.t_us - last_imu_us_) * 1e-6;
  if (dt <= 0) return;  // readers reject unsorted input; a live source may repeat a sample
  const std::int64_t prev_us = last_imu_us_;
  last_imu_us_ = s.t_us;
  if (bias_pending_) look_for_rest(s);
  const Eigen::Vector3d w = s.gyro_rad_s - bias_ - tilt_bias_ - yaw_bias_rad_s_ * up_imu_;
  const bool gap = dt > cfg_.imu.max_gap_s && nominal_imu_dt_s_ > 0;
  if (gap) {
    if (++gaps_ <= 5) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "IMU gap of %.3f s at t = %.3f s: bridged at the mean rate, the scans over it "
                    "get a wider yaw prior",
                    dt, prev_us * 1e-6);
      warnings_.push_back(buf);
    }
    previous_gap_end_us_ = gap_end_us_;
    gap_start_us_ = prev_us;
    gap_end_us_ = s.t_us;
    // The recovery test waits until the low-pass has settled on the samples after the gap.
    recovery_check_us_ = s.t_us + static_cast<std::int64_t>(3 * cfg_.imu.accel_lowpass_s * 1e6);
    recovery_armed_ = true;
    recovering_ = false;
  } else {
    nominal_imu_dt_s_ = dt;
  }
  const Eigen::Vector3d w_step = gap ? Eigen::Vector3d(0.5 * (w + last_gyro_)) : w;
  last_gyro_ = w;
  // Low-passed specific force for the gravity reference (imu.accel_lowpass_s): chassis
  // vibration at an IMU off the rotation axis is metres per second squared at 10-20 Hz.
  const double tau_s = cfg_.imu.accel_lowpass_s;
  if (!accel_lp_init_ || tau_s <= 0 || gap) {
    accel_lp_ = s.accel_m_s2;
    accel_lp_init_ = true;
  } else {
    accel_lp_ += (dt / (tau_s + dt)) * (s.accel_m_s2 - accel_lp_);
  }
  if (cfg_.imu.source == OrientationSource::kMadgwick) {
    const Eigen::Vector3d a_ref = gravity_source(w_step, accel_lp_);
    const Eigen::Vector3d up_imu = madgwick_.orientation().conjugate() * Eigen::Vector3d::UnitZ();
    if (bias_pending_ && dt <= cfg_.imu.max_gap_s) learn_tilt_bias(up_imu, a_ref, dt);
    madgwick_.set_beta(recover_after_gap(s.t_us, dt, up_imu, a_ref));
    if (gap) {
      // Nominal steps over the gap, so the first-order quaternion step stays accurate.
      const int steps = int(std::ceil(dt / nominal_imu_dt_s_));
      for (int k = 0; k < steps; ++k) madgwick_.update(w_step, a_ref, dt / steps);
    } else {
      madgwick_.update(w, a_ref, dt);
    }
    attitude_.push(s.t_us, madgwick_.orientation());
    if (have_pose_) {
      // Nothing is integrated over a gap; the scans that overlap it carry the velocity from
      // before it (imu.gap_prior_translation) or take the registered one (update_submaps).
      const Eigen::Matrix3d R_w_imu =
          rot_z(yaw_correction_) * madgwick_.orientation().toRotationMatrix();
      if (!gap) imu_dv_sum_ += (R_w_imu * s.accel_m_s2 - Eigen::Vector3d(0, 0, gravity_m_s2_)) * dt;
      imu_dv_.push_back({s.t_us, imu_dv_sum_});
    }
  } else {
    // RT&R-style single-axis assumption: the body z rate is taken as the world yaw rate.
    gyro_yaw_ += (cfg_.T_base_imu.linear() * w_step).z() * dt;
    attitude_.push(s.t_us,
                   Eigen::Quaterniond(Eigen::AngleAxisd(gyro_yaw_, Eigen::Vector3d::UnitZ())));
  }
}

// The accelerometer sample Madgwick takes as "up": with compensate_acceleration, minus the
// vehicle's own acceleration, i.e. the centripetal part (gyro x the latest registered velocity)
// and the along-track part (update_along_track_accel), both brought from the odometry world
// (which differs from Madgwick's by the accumulated yaw correction) into the IMU frame.
Eigen::Vector3d Odometry::gravity_source(const Eigen::Vector3d& gyro_rad_s,
                                         const Eigen::Vector3d& accel_m_s2) const {
  if (!cfg_.imu.compensate_acceleration || !have_pose_) return accel_m_s2;
  const Eigen::Matrix3d R_mw_imu = madgwick_.orientation().toRotationMatrix();
  const Eigen::Matrix3d R_imu_w = R_mw_imu.transpose() * rot_z(-yaw_correction_);
  return gravity_reference(accel_m_s2, gyro_rad_s, R_imu_w * registered_velocity_world_) -
         R_imu_w * accel_along_track_world_;
}

Eigen::Matrix3d Odometry::R_world_base_imu(std::int64_t t_us) const {
  switch (cfg_.imu.source) {
    case OrientationSource::kMadgwick: {
      const auto q = attitude_.at(t_us);
      const Eigen::Matrix3d R_w_imu = q ? q->toRotationMatrix() : Eigen::Matrix3d::Identity();
      return R_w_imu * cfg_.T_base_imu.linear().transpose();
    }
    case OrientationSource::kGyroZ: {
      const auto q = attitude_.at(t_us);
      return q ? q->toRotationMatrix() : Eigen::Matrix3d::Identity();
    }
    case OrientationSource::kNone: {
      const Eigen::Matrix3d R_w_base =
          T_world_radar_.linear() * cfg_.T_base_radar.linear().transpose();
      const double dt = have_pose_ ? double(t_us - t_prev_us_) * 1e-6 : 0.0;
      return rot_z(heading_of(R_w_base) + yaw_rate_ * dt);
    }
  }
  return Eigen::Matrix3d::Identity();
}

Eigen::Matrix3d Odometry::R_world_base(std::int64_t t_us) const {
  return R_world_radar(t_us) * cfg_.T_base_radar.linear().transpose();
}

Eigen::Matrix3d Odometry::R_world_radar(std::int64_t t_us) const {
  return rot_z(yaw_correction_) * R_world_base_imu(t_us) * cfg_.T_base_radar.linear();
}

ScanResult Odometry::add_scan(const PolarScan& scan) {
  const auto t_start = Clock::now();
  ScanResult out;
  ScanDiagnostics& d = out.diag;
  ScanState s;

  auto t = Clock::now();
  s.features = extract_k_strongest(scan, cfg_.features);
  d.features = static_cast<int>(s.features.size());
  d.ms_features = ms_since(t);
  // The pose describes the earliest azimuth that gave a feature (the frame deskew maps into).
  s.t0_us = scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.front();
  s.t_end_us = scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.back();
  if (!s.features.empty()) {
    s.t0_us = s.features.front().t_us;
    for (const auto& f : s.features) s.t0_us = std::min(s.t0_us, f.t_us);
  }

  if (!imu_ready_ && cfg_.imu.source != OrientationSource::kNone && !startup_.empty() &&
      radar_says_moving(s.features)) {
    const double span_s = double(startup_.back().t_us - startup_.front().t_us) * 1e-6;
    initialise_moving(estimate_static_window(startup_, span_s), "the radar sees it move");
  }
  if (!imu_ready_) {
    d.status = ScanStatus::kImuNotReady;
    out.pose = static_window_pose(s.t0_us);
    d.ms_total = ms_since(t_start);
    return out;
  }

  enter_transition(s);
  d.tilt_transition = s.in_transition;
  predict(s);
  after_tilt_reset(s);
  t = Clock::now();
  // A velocity carried as the IMU's is not the radar's (predicted_radar_velocity).
  const bool imu_velocity = velocity_point_in_radar_ != Eigen::Vector3d::Zero();
  deskew(s, imu_velocity ? predicted_radar_velocity(s) : velocity_world_);
  d.ms_deskew = ms_since(t);
  t = Clock::now();
  find_submap(s, d);
  d.ms_lookup = ms_since(t);
  if (s.submap) {
    register_scan(s, d);  // runs the tilt filter on each pass
    lift_to_6dof(s, d);
  }
  t = Clock::now();
  update_submaps(s, d);
  d.ms_update = ms_since(t);
  d.tilt_aid_deg = aid_tilt(s.t0_us);

  out.pose = {s.t0_us * 1e-6, s.T_est * cfg_.T_base_radar.inverse()};
  d.yaw_bias_rad_s = yaw_bias_rad_s_;
  d.along_track_accel_m_s2 = accel_along_track_world_.norm();
  d.ms_total = ms_since(t_start);
  return out;
}

StampedPose Odometry::static_window_pose(std::int64_t t0_us) const {
  // Inside the static window the vehicle is at rest at the origin by assumption, level as the
  // accelerometer says so far.
  Eigen::Isometry3d T_w_base = Eigen::Isometry3d::Identity();
  if (!startup_.empty() && cfg_.imu.source == OrientationSource::kMadgwick) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (const auto& sample : startup_) a += sample.accel_m_s2;
    T_w_base.linear() =
        tilt_from_accel(a).toRotationMatrix() * cfg_.T_base_imu.linear().transpose();
  }
  return {t0_us * 1e-6, T_w_base};
}

bool Odometry::velocity_filter() const {
  return cfg_.imu.velocity_gain < 1.0 && cfg_.imu.source == OrientationSource::kMadgwick;
}

bool Odometry::transition_guard() const {
  return cfg_.imu.transition_tilt_deg > 0 && cfg_.imu.source == OrientationSource::kMadgwick;
}

// imu.unknown_bias_gain: an unremoved gyro bias b turns the estimated up away from gravity, and
// up x g grows along the part of b across gravity. Only the error beyond kHeldTilt_deg is
// learned: Madgwick itself holds a bias up to 2 beta, and a smaller error is mostly unmodelled
// acceleration.
void Odometry::learn_tilt_bias(const Eigen::Vector3d& up_imu, const Eigen::Vector3d& gravity_imu,
                               double dt_s) {
  constexpr double kHeldTilt_deg = 3.0;
  if (gravity_imu.norm() == 0) return;
  const Eigen::Vector3d e = up_imu.cross(gravity_imu.normalized());
  const double e_rad = e.norm(), held_rad = deg2rad(kHeldTilt_deg);
  if (e_rad > held_rad)
    tilt_bias_ += cfg_.imu.unknown_bias_gain * (1 - held_rad / e_rad) * e * dt_s;
}

// The Madgwick gain, and the recovery after an IMU gap (imu.recovery_tilt_deg,
// imu.recovery_average_s). One test per gap, once the low-pass has settled: if the accelerometer
// then disagrees with the bridged attitude by more than recovery_tilt_deg, the tilt is set to the
// accelerometer's, and for recovery_average_s it follows the running mean of the accelerometer's
// gravity direction since then, the gyro alone carrying it between samples (gain 0). The offset
// the gap left is constant in the world frame under the gyro, so each sample's share of the mean
// is dt over the time since the reset. Not a standing test, and not a gain on the instantaneous
// disagreement: on a rolling quarry floor the compensated accelerometer is off the true attitude
// by up to 5 deg for a second at a time, and a gain that answers it follows it.
double Odometry::recover_after_gap(std::int64_t t_us, double dt_s, const Eigen::Vector3d& up_imu,
                                   const Eigen::Vector3d& gravity_imu) {
  const ImuConfig& c = cfg_.imu;
  if (recovery_armed_ && t_us >= recovery_check_us_ && gravity_imu.norm() > 0) {
    recovery_armed_ = false;
    const Eigen::Vector3d g_hat = gravity_imu.normalized();
    recovering_ =
        c.recovery_average_s > 0 && rad2deg(up_imu.cross(g_hat).norm()) > c.recovery_tilt_deg;
    // The smallest rotation that turns the estimated up onto the accelerometer's: the smallest
    // missed rotation that explains the disagreement (the accelerometer says nothing of the
    // heading). Keeping the forward axis's heading instead was tried: right for a hidden tilt
    // that mixes pitch and roll, 7 deg wrong where a gap hid 50 deg of pitch change in the
    // independent world's trench.
    if (recovering_) {
      const auto base_heading = [&] {
        return heading_of(madgwick_.orientation().toRotationMatrix() *
                          cfg_.T_base_imu.linear().transpose());
      };
      const double heading_before = base_heading();
      madgwick_.set_orientation(
          (madgwick_.orientation() * Eigen::Quaterniond::FromTwoVectors(g_hat, up_imu))
              .normalized());
      tilt_reset_ = true;
      reset_heading_rad_ = wrap_angle(base_heading() - heading_before);
      recovery_start_us_ = t_us;
      recovery_end_us_ = t_us + static_cast<std::int64_t>(c.recovery_average_s * 1e6);
    }
  } else if (recovering_ && t_us >= recovery_end_us_) {
    recovering_ = false;
  } else if (recovering_ && gravity_imu.norm() > 0) {
    const double since_s = double(t_us - recovery_start_us_) * 1e-6;
    const double share = dt_s / (since_s + dt_s);
    const Eigen::Quaterniond q = madgwick_.orientation();
    const Eigen::Quaterniond to_up =
        Eigen::Quaterniond::FromTwoVectors(q * gravity_imu.normalized(), Eigen::Vector3d::UnitZ());
    madgwick_.set_orientation(
        (Eigen::Quaterniond::Identity().slerp(share, to_up) * q).normalized());
  }
  return recovering_ ? 0.0 : c.madgwick_beta;
}

Eigen::Vector3d Odometry::imu_dv_at(std::int64_t t_us) const {
  if (imu_dv_.empty() || t_us <= imu_dv_.front().first)
    return imu_dv_.empty() ? imu_dv_sum_ : imu_dv_.front().second;
  if (t_us >= imu_dv_.back().first) return imu_dv_.back().second;
  const auto b = std::lower_bound(imu_dv_.begin(), imu_dv_.end(), t_us,
                                  [](const auto& e, std::int64_t t) { return e.first < t; });
  const auto a = std::prev(b);
  const double f = double(t_us - a->first) / double(b->first - a->first);
  return (1 - f) * a->second + f * b->second;
}

// The IMU's velocity a tilt transition restarts from, at end_us, from registrations alone
// (imu.transition_lookback_s): the IMU positions registered since max(end_us - lookback,
// not_before_us), outside any transition, fitted by least squares. kVehicle: p(t) = p_end +
// integral from end_us to t of R_world_base w, w = (forward, lateral, 0) constant in the
// vehicle's frame. kWorld: per axis p(t) = p_end + v (t - t_end) + D(t), D the accelerometer's
// double integral from end_us. With the positions of transition scans in it, the fit would feed
// on its own output on a rolling floor. Nothing is integrated over an IMU gap, so no position
// before one is used.
bool Odometry::fitted_velocity_before(std::int64_t end_us, std::int64_t not_before_us,
                                      Eigen::Vector3d& v_world) const {
  const double lookback_s = cfg_.imu.transition_lookback_s;
  const auto begin_us =
      std::max(end_us - static_cast<std::int64_t>(lookback_s * 1e6), not_before_us);
  if (cfg_.imu.transition_fit_frame == TransitionFitFrame::kWorld) {
    Eigen::Matrix<double, 2, 3> x;
    const auto [used, span_s] = fit_positions_against_accelerometer(
        past_scans_, end_us, begin_us, [this](std::int64_t t_us) { return imu_dv_at(t_us); }, x);
    if (used < 3 || span_s < 0.5 * lookback_s || !x.allFinite()) return false;
    v_world = x.row(1).transpose();
    return true;
  }
  // Unknowns: the horizontal position at end_us and w's two components; A is the attitude's
  // integral from end_us to each scan.
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  const auto [used, span_s] = visit_back_with_integral(
      past_scans_, end_us, begin_us,
      [this](std::int64_t t_us) -> Eigen::Matrix3d { return R_world_base(t_us); },
      [&](const PastScan& scan, const Eigen::Matrix3d& A) {
        for (int row = 0; row < 2; ++row) {
          const Eigen::Vector4d j(row == 0, row == 1, A(row, 0), A(row, 1));
          H += j * j.transpose();
          g += j * scan.p_imu_world(row);
        }
      });
  if (used < 3 || span_s < 0.5 * lookback_s) return false;
  const Eigen::Vector4d x = H.ldlt().solve(g);
  if (!x.allFinite()) return false;
  v_world = R_world_base(end_us) * Eigen::Vector3d(x(2), x(3), 0.0);
  return true;
}

// The horizontal acceleration the accelerometer misses (imu.tilt_aid_window_s), world frame:
// the IMU positions registered over the window before end_us (none before not_before_us, none
// in a transition) fitted per axis with p(t) = p0 + v t + D(t) + 1/2 b t^2, t from end_us, where
// D is the double integral of the accelerometer's velocity change since end_us (trapezoid, at
// most 50 ms steps). Needs positions over at least 80 % of the window.
bool Odometry::horizontal_accel_leak(std::int64_t end_us, std::int64_t not_before_us,
                                     double window_s, Eigen::Vector2d& leak_m_s2) const {
  const auto begin_us = std::max(end_us - static_cast<std::int64_t>(window_s * 1e6), not_before_us);
  Eigen::Matrix<double, 3, 3> x;
  const auto [used, span_s] = fit_positions_against_accelerometer(
      past_scans_, end_us, begin_us, [this](std::int64_t t_us) { return imu_dv_at(t_us); }, x);
  if (used < 5 || span_s < 0.8 * window_s || !x.allFinite()) return false;
  leak_m_s2 = x.block<1, 2>(2, 0).transpose();
  return true;
}

// imu.tilt_aid_window_s: computed acceleration = R_est f - g z = a + g (E z - z) for a small
// attitude error E = R_est R_true^T, and the fit sees the opposite of that leak, so the true up
// lies at E z = (-b / g, 1) in the estimate's world. The smallest rotation that takes it to z is
// applied to the attitude. Not over an IMU gap (nothing is integrated over one) nor during a
// tilt reset's recovery, and each window lies after the last correction. Returns the angle, deg.
double Odometry::aid_tilt(std::int64_t t_us) {
  const ImuConfig& c = cfg_.imu;
  if (c.tilt_aid_window_s <= 0 || c.source != OrientationSource::kMadgwick || !have_pose_ ||
      bias_pending_ || recovering_)
    return 0;
  std::int64_t not_before_us = std::max(tilt_aid_us_, recovery_end_us_);
  if (gaps_ > 0) not_before_us = std::max(not_before_us, gap_end_us_);
  Eigen::Vector2d leak;
  if (!horizontal_accel_leak(t_us, not_before_us, c.tilt_aid_window_s, leak)) return 0;
  const double norm = leak.norm();
  if (norm <= c.tilt_aid_min_m_s2) return 0;
  leak *= 1.0 - c.tilt_aid_min_m_s2 / norm;
  // Into Madgwick's world, which the estimate's is turned from by the heading correction.
  const Eigen::Vector3d b = rot_z(-yaw_correction_) * Eigen::Vector3d(leak.x(), leak.y(), 0.0);
  const Eigen::Vector3d true_up =
      Eigen::Vector3d(-b.x() / gravity_m_s2_, -b.y() / gravity_m_s2_, 1.0).normalized();
  madgwick_.set_orientation((Eigen::Quaterniond::FromTwoVectors(true_up, Eigen::Vector3d::UnitZ()) *
                             madgwick_.orientation())
                                .normalized());
  tilt_aid_us_ = t_us;
  return rad2deg(std::acos(std::clamp(true_up.z(), -1.0, 1.0)));
}

// The velocity an IMU gap is carried with (imu.gap_prior_translation), and a transition's with
// imu.transition_lookback_s 0: the mean of consecutive pairs of scans outside any transition over
// the kLookback_s before end_us, none before not_before_us (one sweep's registered velocity
// jitters by 0.2-0.35 m/s, so several are averaged), each brought to end_us by the
// accelerometer. The fit of fitted_velocity_before was tried for the gaps too and lost (30 gaps on
// tiro's quarry: KITTI 2-D median 1.05 -> 1.23 %; the ditch's 3-D 1.33 -> 1.56 %,
// docs/benchmark.md session 19). Nothing is integrated over an IMU gap, so no pair before one
// can be brought forward. of_imu: the IMU's velocity (a transition's, carried through the lever),
// else the radar's (a gap's: over a gap the attitude is a bridged guess, and the lever would turn
// its error into translation, 0.1-0.4 points of KITTI 2-D on gaps in the ditch's trench).
bool Odometry::pair_velocity_before(std::int64_t end_us, std::int64_t not_before_us, bool of_imu,
                                    Eigen::Vector3d& v_world) const {
  constexpr double kLookback_s = 1.5;
  const auto begin_us =
      std::max(end_us - static_cast<std::int64_t>(kLookback_s * 1e6), not_before_us);
  Eigen::Vector3d v_sum = Eigen::Vector3d::Zero();
  int pairs = 0;
  std::int64_t first_us = 0, last_us = 0;
  for (std::size_t i = 1; i < past_scans_.size(); ++i) {
    const PastScan& p0 = past_scans_[i - 1];
    const PastScan& p1 = past_scans_[i];
    if (p0.t_us < begin_us || p1.t_us > end_us || p0.in_transition || p1.in_transition) continue;
    const double dt_s = double(p1.t_us - p0.t_us) * 1e-6;
    if (dt_s <= 0) continue;
    // Each pair's mean velocity, brought to the end of the lookback by the accelerometer.
    const Eigen::Vector3d half = 0.5 * (imu_dv_at(p1.t_us) - imu_dv_at(p0.t_us));
    const Eigen::Vector3d dp =
        of_imu ? p1.p_imu_world - p0.p_imu_world : p1.p_radar_world - p0.p_radar_world;
    v_sum += dp / dt_s + half + (imu_dv_at(end_us) - imu_dv_at(p1.t_us));
    if (pairs++ == 0) first_us = p0.t_us;
    last_us = p1.t_us;
  }
  if (pairs < 2 || double(last_us - first_us) * 1e-6 < 0.5 * kLookback_s) return false;
  v_world = v_sum / pairs;
  return true;
}

bool Odometry::over_gap(const ScanState& s) const {
  return gaps_ > 0 && s.t_end_us >= gap_start_us_ && s.t0_us <= recovery_check_us_;
}

// imu.gap_prior_translation: the scans over an IMU gap, and up to the attitude test after it
// (imu.recovery_tilt_deg), see the world through the bridged attitude, which misses any tilt
// change inside the gap (20 deg of pitch at the foot of tiro's quarry ramp). They take their
// translation from the velocity registered before the gap, and only the heading from their
// registration, as in a tilt transition.
bool Odometry::carry_over_gap(ScanState& s, bool was_in) {
  if (!cfg_.imu.gap_prior_translation || cfg_.imu.source != OrientationSource::kMadgwick ||
      gaps_ == 0 || !have_pose_)
    return false;
  if (!over_gap(s)) {
    carrying_gap_ = false;
    return false;
  }
  if (!(was_in && carrying_gap_)) {
    if (!velocity_known_) return false;
    // Nothing is integrated over the gap, so the velocity is the one before it.
    const std::int64_t end_us = std::min(gap_start_us_, t_prev_us_);
    Eigen::Vector3d v_b;
    if (!pair_velocity_before(end_us, previous_gap_end_us_, false, v_b)) return false;
    velocity_world_ = v_b + (imu_dv_at(t_prev_us_) - imu_dv_at(end_us));
    velocity_point_in_radar_.setZero();
    transition_without_accel_ = false;
    transition_start_us_ = s.t0_us;
  }
  carrying_gap_ = true;
  s.in_transition = in_transition_ = true;
  return true;
}

// imu.transition_gap_wait_s: until when a transition carries its velocity without the
// accelerometer after the last IMU gap and the recovery of its tilt reset (0 without a gap).
std::int64_t Odometry::accel_untrusted_until_us() const {
  if (gaps_ == 0) return 0;
  const auto wait_us = static_cast<std::int64_t>(cfg_.imu.transition_gap_wait_s * 1e6);
  return std::max(gap_end_us_, recovery_end_us_) + wait_us;
}

// Tilt transition test (imu.transition_tilt_deg): how far the body's up axis turned over the
// last transition_window_s. On entering a transition the registrations of that window are
// suspect (they see terrain that moves with the vehicle), so the velocity restarts from the one
// measured before the window, carried forward by the accelerometer. (Restarting the position
// too was tried: on tiro's rolling quarry floor it jumped by metres.)
void Odometry::enter_transition(ScanState& s) {
  const ImuConfig& c = cfg_.imu;
  const bool was_in = in_transition_;
  in_transition_ = false;
  if (carry_over_gap(s, was_in)) return;
  // Only with an attitude that can carry the velocity: not while it recovers from an IMU gap
  // (imu.recovery_average_s; it turns without the vehicle tilting), and not while the gyro
  // bias is unknown (a moving start before its first rest: 2 deg of roll error left the guard
  // at 4.77 % KITTI 2-D on the moving-start reliability run, 0.79 % without it).
  if (!transition_guard() || !have_pose_ || !velocity_known_ || recovering_ || bias_pending_)
    return;
  // For imu.transition_gap_wait_s after an IMU gap a tilt error the gap left would leak gravity
  // into the accelerometer: the velocity is carried unchanged.
  const bool without_accel = s.t0_us < accel_untrusted_until_us();
  const auto window_us = static_cast<std::int64_t>(c.transition_window_s * 1e6);
  // An IMU gap in the window makes its tilt change a bridged guess (in a turn it looks like a
  // transition); the velocity before the window is measured after the gap (below).
  const std::int64_t after_gap_us = gaps_ > 0 ? gap_end_us_ : 0;
  if (after_gap_us > s.t0_us - window_us) return;
  const Eigen::Vector3d up_now = R_world_base_imu(s.t0_us).col(2);
  const Eigen::Vector3d up_then = R_world_base_imu(s.t0_us - window_us).col(2);
  const double turned_rad = std::acos(std::clamp(up_now.dot(up_then), -1.0, 1.0));
  if (turned_rad <= deg2rad(c.transition_tilt_deg)) {
    carry_expired_ = false;
    return;
  }
  if (was_in) {
    // imu.transition_max_s: the registration takes over, and the guard does not re-enter
    // until the tilt has steadied (a re-entry would restart from the transition's own scans).
    const double carried_s = double(s.t0_us - transition_start_us_) * 1e-6;
    if (c.transition_max_s > 0 && carried_s > c.transition_max_s) {
      carry_expired_ = true;
      return;
    }
    s.in_transition = in_transition_ = true;
    return;
  }
  if (carry_expired_) return;
  const std::int64_t end_us = s.t0_us - window_us;
  Eigen::Vector3d v_b;
  const bool measured = cfg_.imu.transition_lookback_s > 0
                            ? fitted_velocity_before(end_us, after_gap_us, v_b)
                            : pair_velocity_before(end_us, after_gap_us, true, v_b);
  if (!measured) return;
  const double t_bp = double(t_prev_us_ - end_us) * 1e-6;
  const Eigen::Vector3d dv = imu_dv_at(t_prev_us_) - imu_dv_at(end_us);
  if (!without_accel && dv.norm() > c.velocity_max_accel_m_s2 * std::max(t_bp, 1e-3)) return;
  velocity_world_ = without_accel ? v_b : Eigen::Vector3d(v_b + dv);
  transition_without_accel_ = without_accel;
  velocity_point_in_radar_ = imu_in_radar();
  transition_start_us_ = s.t0_us;
  s.in_transition = in_transition_ = true;
}

// Prior (Sec. III, last paragraphs): constant velocity for the translation, the IMU (Madgwick,
// corrected by the registered heading) for the rotation, at the scan's earliest azimuth. With
// the velocity filter the accelerometer's velocity change over the interval is added
// (trapezoid: half of it acts over the whole interval).
void Odometry::predict(ScanState& s) const {
  s.T_pred.linear() = R_world_radar(s.t0_us);
  if (have_pose_) {
    const double dt = double(s.t0_us - t_prev_us_) * 1e-6;
    // A transition carries the accelerometer unless it began in the wait after an IMU gap.
    if (s.in_transition ? !transition_without_accel_ : velocity_filter())
      s.imu_dv = imu_dv_at(s.t0_us) - imu_dv_at(t_prev_us_);
    // The point the velocity belongs to moves with it; the radar turns about that point with
    // the attitude (a lever's swing, for the IMU's velocity).
    const Eigen::Vector3d& r = velocity_point_in_radar_;
    const Eigen::Vector3d p_moved = T_world_radar_ * r + (velocity_world_ + 0.5 * s.imu_dv) * dt;
    s.T_pred.translation() = p_moved - s.T_pred.linear() * r;
  } else {
    // First scan: the body is at the origin.
    s.T_pred.translation() = -(s.T_pred.linear() * cfg_.T_base_radar.inverse().translation());
  }
  s.T_est = s.T_pred;
  // An IMU gap since the previous scan (or reaching into this sweep) makes the IMU's heading an
  // extrapolation: the registration gets a wider yaw prior for these scans.
  if (gaps_ > 0 && gap_end_us_ > t_prev_us_ && gap_start_us_ <= s.t_end_us) {
    s.imu_gap_s = double(gap_end_us_ - gap_start_us_) * 1e-6;
    s.yaw_sigma_deg = cfg_.imu.gap_yaw_sigma_deg_per_s * s.imu_gap_s;
  }
}

// After a tilt reset (recover_after_gap), the first scan past the gap (imu.gap_heading_from_map).
// The scans over the gap were levelled with the bridged attitude, and the reset turned the
// heading too (by about pitch x roll of the error it removed); what they put into the submaps is
// undone, so that this scan registers to the map from before the gap, with a yaw prior as wide
// as the gap and the reset may have turned the heading. Its translation stays the prior's: that
// map may lie at another tilt, and it gives the heading but not the distance.
void Odometry::after_tilt_reset(ScanState& s) {
  if (over_gap(s)) return;
  const bool reset = std::exchange(tilt_reset_, false);
  if (!submaps_.checkpoint_open()) return;
  if (reset && cfg_.imu.gap_heading_from_map && have_pose_ && submaps_.roll_back(s.T_pred)) {
    s.after_reset = true;
    if (gaps_ <= 5) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the tilt was reset after the IMU gap at t = %.3f s: the submaps built over it "
                    "were undone, and the heading is registered to the map from before it",
                    gap_start_us_ * 1e-6);
      warnings_.push_back(buf);
    }
    const double gap_s = double(gap_end_us_ - gap_start_us_) * 1e-6;
    s.imu_gap_s = std::max(s.imu_gap_s, gap_s);
    s.yaw_sigma_deg = std::max(s.yaw_sigma_deg, std::hypot(cfg_.imu.gap_yaw_sigma_deg_per_s * gap_s,
                                                           rad2deg(reset_heading_rad_)));
  }
  submaps_.end_checkpoint();
}

// The radar's own mean velocity from the previous pose to the prior, for the first deskew pass
// while the velocity carried is the IMU's (it differs by the lever's swing).
Eigen::Vector3d Odometry::predicted_radar_velocity(const ScanState& s) const {
  const double dt = double(s.t0_us - t_prev_us_) * 1e-6;
  if (!have_pose_ || dt <= 0) return Eigen::Vector3d::Zero();
  return (s.T_pred.translation() - T_world_radar_.translation()) / dt;
}

// 3-D deskew (Sec. III): every point into the radar frame at the earliest azimuth, with the
// orientation slerped at its own azimuth time (and, as an option, the translation).
void Odometry::deskew(ScanState& s, const Eigen::Vector3d& velocity_world_m_s) const {
  const auto rot = [this](std::int64_t tt) { return R_world_radar(tt); };
  s.points = deskew_points(s.features, rot, velocity_world_m_s, cfg_.deskew);
}

// Tilt-proximity submap search (Sec. III): the closest stored submap within r_submap whose roll
// and pitch differ by less than theta_tilt; it yields q_r (here R_tilt and T_sub_pred) and Q.
// No match: the paper resets the velocity; see NoSubmapPolicy for the fallback.
void Odometry::find_submap(ScanState& s, ScanDiagnostics& d) {
  s.submap = submaps_.lookup(s.T_pred, last_submap_id_);
  // After a tilt reset the heading is corrected against the map from before the gap: a submap
  // nearer the scan's own tilt, farther off, gives a better heading than a near one at another.
  if (!s.submap && s.after_reset) {
    s.submap = submaps_.lookup_nearest_tilt(s.T_pred);
    s.fallback = s.submap != nullptr;
  }
  if (!s.submap && have_pose_ && cfg_.on_no_submap == NoSubmapPolicy::kNearestWithTiltFilter) {
    s.submap = submaps_.lookup_fallback(s.T_pred);
    s.fallback = s.submap != nullptr;
  }
  if (!s.submap) {
    d.status = ScanStatus::kNoSubmap;
    return;
  }
  d.matched_submap = s.submap->id;
  s.T_sub_pred = s.submap->T_world_anchor.inverse() * s.T_pred;
  const Eigen::Matrix3d& R_sub_scan = s.T_sub_pred.linear();
  s.R_tilt = rot_z(-heading_of(R_sub_scan)) * R_sub_scan;
}

// Tilt filter (Sec. III, Eq. 1): Cauchy weight of each point's vertical displacement under q_r's
// roll and pitch, hard threshold tau_tilt, then the d_voxel centroids the ICP registers.
void Odometry::tilt_filter(const ScanState& s, std::vector<Eigen::Vector2d>& source,
                           std::vector<double>& weights, ScanDiagnostics& d) const {
  const auto filtered = apply_tilt_filter(s.points, s.T_sub_pred.linear(), cfg_.tilt_filter);
  d.after_tilt_filter = static_cast<int>(filtered.points.size());
  VoxelGrid2D grid(cfg_.icp.voxel_m);
  for (std::size_t i = 0; i < filtered.points.size(); ++i)
    grid.add((s.R_tilt * filtered.points[i].p).head<2>(), filtered.weights[i]);
  source = grid.centroids();
  weights = grid.mean_weights();
  d.source_voxels = static_cast<int>(source.size());
}

// Whether anything is known to have thrown the prior's velocity off (SubmapConfig::
// young_submap_scans): an unknown gyro bias (moving start), an IMU gap, the attitude's recovery
// from one, a tilt reset. After them prior_trusted decides, from the registrations.
bool Odometry::prior_settled(const ScanState& s) const {
  return !(bias_pending_ || recovering_ || s.after_reset || s.imu_gap_s > 0);
}

// Whether the registrations that were free to disagree with the prior have lately agreed with it
// (SubmapConfig::young_submap_check_s): the running mean of how far they land from it, as a
// velocity, is within young_submap_max_prior_error_m_s. After a 2 s IMU gap on tiro's quarry
// winter s3 (57.6 s) it was 0.7-1.4 m/s for 15 s; in steady driving its median is 0.02-0.06 m/s.
bool Odometry::prior_trusted() const {
  const SubmapConfig& c = cfg_.submaps;
  if (c.young_submap_check_s <= 0) return true;
  if (!prior_checked_) return false;
  return prior_error_mean_m_s_.norm() <= c.young_submap_max_prior_error_m_s;
}

// A scan registered against a grown submap, with its translation free, checks the prior: the
// running mean (time constant young_submap_check_s) of registered minus predicted position over
// the interval. A scan that leaned on the prior or took its translation tells nothing about it;
// a lost registration or an IMU gap forgets the mean.
void Odometry::check_prior(const ScanState& s, ScanDiagnostics& d) {
  const SubmapConfig& c = cfg_.submaps;
  if (c.young_submap_scans <= 0 || !have_pose_) return;
  const bool lost =
      d.status == ScanStatus::kNoSubmap || d.status == ScanStatus::kRegistrationFailed;
  if (lost || s.imu_gap_s > 0 || s.after_reset) {
    prior_checked_ = false;
    return;
  }
  const double dt_s = double(s.t0_us - t_prev_us_) * 1e-6;
  if (d.status != ScanStatus::kRegistered || s.in_transition || d.young_submap_prior ||
      s.submap->scans <= c.young_submap_scans || dt_s <= 0)
    return;
  const Eigen::Vector2d error_m_s =
      (s.T_est.translation() - s.T_pred.translation()).head<2>() / dt_s;
  const double since_s = double(s.t0_us - prior_checked_us_) * 1e-6;
  const double a =
      prior_checked_ ? std::clamp(since_s / std::max(c.young_submap_check_s, 1e-3), 0.0, 1.0) : 1.0;
  prior_error_mean_m_s_ = (1 - a) * prior_error_mean_m_s_ + a * error_m_s;
  prior_checked_us_ = s.t0_us;
  prior_checked_ = true;
  d.prior_error_m_s = prior_error_mean_m_s_.norm();
}

// Point-to-point ICP (Sec. III) in the submap plane from the prior. With translational deskew
// (the paper's future work) each further pass re-deskews with the velocity this scan's own
// registration implies (see DeskewConfig::translation_passes).
void Odometry::register_scan(ScanState& s, ScanDiagnostics& d) const {
  const double yaw0 = heading_of(s.T_sub_pred.linear());
  Eigen::Isometry2d prediction = Eigen::Isometry2d::Identity();
  prediction.linear() = Eigen::Rotation2Dd(yaw0).toRotationMatrix();
  prediction.translation() = s.T_sub_pred.translation().head<2>();
  Eigen::Isometry2d guess = prediction;
  const PointIndex2D& target = s.submap->search_index();
  d.submap_points = static_cast<int>(target.points().size());
  const int passes =
      cfg_.deskew.translation && have_pose_ ? std::max(1, cfg_.deskew.translation_passes) : 1;
  std::vector<Eigen::Vector2d> source;
  std::vector<double> weights;
  IcpConfig icp_cfg = cfg_.icp;
  if (s.imu_gap_s > 0) {
    d.imu_gap_s = s.imu_gap_s;
    icp_cfg.prior_sigma_yaw_deg = std::max(icp_cfg.prior_sigma_yaw_deg, s.yaw_sigma_deg);
    icp_cfg.max_correction_deg =
        std::max(icp_cfg.max_correction_deg, 3.0 * icp_cfg.prior_sigma_yaw_deg);
  }
  // The heading-only registration after a tilt reset: the translation it solves with the heading
  // may move as far as the carry over the gap can be off (imu.gap_heading_translation_sigma_m).
  if (s.after_reset) {
    icp_cfg.prior_sigma_m =
        std::max(icp_cfg.prior_sigma_m, cfg_.imu.gap_heading_translation_sigma_m);
    icp_cfg.max_correction_m = std::max(icp_cfg.max_correction_m, 3.0 * icp_cfg.prior_sigma_m);
  }
  // A submap just started (SubmapConfig::young_submap_scans, experimental): the translation leans
  // on the prior, unless that prior may still be off.
  if (s.submap->scans <= cfg_.submaps.young_submap_scans && prior_settled(s) && prior_trusted()) {
    icp_cfg.prior_sigma_m =
        std::min(icp_cfg.prior_sigma_m, cfg_.submaps.young_submap_prior_sigma_m);
    d.young_submap_prior = true;
  }
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) {
      const double dt = double(s.t0_us - t_prev_us_) * 1e-6;
      if (dt <= 0) break;
      const Eigen::Vector2d xy =
          s.in_transition ? prediction.translation() : s.icp.T_target_source.translation();
      const Eigen::Vector3d p_world =
          s.submap->T_world_anchor *
          Eigen::Vector3d(xy.x(), xy.y(), s.T_sub_pred.translation().z());
      deskew(s, (p_world - T_world_radar_.translation()) / dt);
      guess = s.icp.T_target_source;
    }
    auto t = Clock::now();
    tilt_filter(s, source, weights, d);
    d.ms_filter += ms_since(t);
    t = Clock::now();
    s.icp = register_icp_2d(source, weights, target, guess, icp_cfg, &prediction);
    d.ms_icp += ms_since(t);
    if (!s.icp.success) break;
  }
  // A submap at another tilt gives the heading but not the distance (SubmapConfig).
  // So does a registration while the tilt changes fast (imu.transition_tilt_deg).
  // And so does the heading-only registration after a tilt reset (after_tilt_reset).
  if (s.icp.success &&
      (s.in_transition || s.after_reset ||
       (s.fallback && cfg_.submaps.fallback_prior_translation &&
        Eigen::AngleAxisd(s.R_tilt).angle() > deg2rad(cfg_.submaps.theta_tilt_deg))))
    s.icp.T_target_source.translation() = prediction.translation();
  d.icp_iterations = s.icp.iterations;
  d.icp_correspondences = s.icp.correspondences;
  d.icp_rmse_m = s.icp.rmse_m;
  if (!s.icp.success) {
    d.status = ScanStatus::kRegistrationFailed;
    d.failure = s.icp.failure;
  } else if (s.fallback) {
    d.status = ScanStatus::kRegisteredFallback;
  }
}

// Output (Sec. III): the registered 2-D pose (x, y, yaw in the submap plane) lifted to 6-DoF
// with the IMU's roll and pitch. Height is chosen so that the body origin's displacement since
// the previous scan lies in the vehicle's own plane (mean of the previous and current radar
// normals): a ground vehicle moves along its chassis plane, which on a 28 deg slope is far from
// the submap's plane. It is the body origin (base_link, above the wheels' contact centre) that
// moves so, not the radar: a radar a lever L along the vehicle from it swings out of that
// plane by L x the pitch change, 0.1 m per sweep and 0.4 m over a ramp's crest for FoMo's
// 0.92 m. A failed registration keeps the prior.
void Odometry::lift_to_6dof(ScanState& s, ScanDiagnostics& d) {
  if (d.status == ScanStatus::kRegistrationFailed) return;
  const Eigen::Isometry3d& T_world_sub = s.submap->T_world_anchor;
  Eigen::Isometry3d T_sub_scan = Eigen::Isometry3d::Identity();
  T_sub_scan.linear() = rot_z(angle_of(s.icp.T_target_source)) * s.R_tilt;
  // The scan's orientation as it will be written: the registration's, or with an IMU the IMU's
  // roll and pitch under the registered heading (dyaw corrects the predicted heading).
  const Eigen::Matrix3d R_world_icp = T_world_sub.linear() * T_sub_scan.linear();
  const bool from_imu = cfg_.imu.source != OrientationSource::kNone;
  const double dyaw =
      from_imu ? wrap_angle(heading_of(R_world_icp) - heading_of(s.T_pred.linear())) : 0.0;
  const Eigen::Matrix3d R_world_scan =
      from_imu ? rot_z(dyaw) * R_world_radar(s.t0_us) : R_world_icp;
  const Eigen::Vector2d xy = s.icp.T_target_source.translation();
  double z = 0.0;
  if (have_pose_) {
    const Eigen::Isometry3d T_sub_prev = T_world_sub.inverse() * T_world_radar_;
    const Eigen::Vector3d n =
        (T_sub_scan.linear().col(2) + T_sub_prev.linear().col(2)).normalized();
    const Eigen::Vector3d p = T_sub_prev.translation();
    // The body origin's swing about the radar between the two written attitudes (these
    // telescope over a run, so the swing adds no drift).
    const Eigen::Vector3d r_base = cfg_.T_base_radar.inverse().translation();
    const Eigen::Vector3d swing =
        T_world_sub.linear().transpose() * (R_world_scan - T_world_radar_.linear()) * r_base;
    z = std::abs(n.z()) > 0.3
            ? p.z() - (n.x() * (xy.x() - p.x()) + n.y() * (xy.y() - p.y()) + n.dot(swing)) / n.z()
            : 0.0;
  }
  T_sub_scan.translation() << xy, z;
  s.T_est.translation() = T_world_sub * T_sub_scan.translation();
  s.T_est.linear() = R_world_scan;
  if (from_imu) {
    const double dt_s = double(s.t0_us - t_prev_us_) * 1e-6;
    if (have_pose_ && dt_s > 0)
      d.gyro_heading_rate_deg_s = rad2deg(
          wrap_angle(heading_of(s.T_pred.linear()) - heading_of(T_world_radar_.linear())) / dt_s);
    yaw_correction_ = wrap_angle(yaw_correction_ + dyaw);
    d.heading_correction_deg = rad2deg(dyaw);
    if (s.icp.yaw_information_pairs > 0) {
      const double innovation = dyaw * (s.icp.yaw_information_pairs + s.icp.yaw_information_prior) /
                                s.icp.yaw_information_pairs;
      d.heading_innovation_deg = rad2deg(innovation);
      update_yaw_bias(s, d, innovation);
    }
  }
}

// Online up-axis gyro bias (imu.online_yaw_bias): a two-state Kalman filter whose measurement is
// the heading innovation, modelled as -(b + e * yaw rate) x yaw_bias_innovation_age_s plus white
// noise. Only b is applied to the gyro. The rate term e takes what is proportional to the turn
// rate, so that it is not read as a bias on a run that turns mostly one way: a gyro scale-factor
// error, and the registration's own tendency to find a little less rotation than there was
// (tiro's simulator has no scale-factor error, yet its 2 km orange loop gives innovations of
// +1.2e-4 rad in left turns and -1.8e-4 rad in right turns; a bias-only filter took them as a
// bias and turned the heading 0.9 deg further off). Scans registered to a submap at another tilt
// (the fallback) or across an IMU gap (a widened prior) measure something else.
void Odometry::update_yaw_bias(const ScanState& s, const ScanDiagnostics& d,
                               double heading_innovation_rad) {
  const ImuConfig& c = cfg_.imu;
  if (!c.online_yaw_bias || c.source != OrientationSource::kMadgwick ||
      d.status != ScanStatus::kRegistered || s.imu_gap_s > 0 || !have_pose_)
    return;
  const double dt_s = double(s.t0_us - t_prev_us_) * 1e-6;
  if (dt_s <= 0) return;
  yaw_bias_cov_(0, 0) += c.gyro_bias_walk_rad_s2_sqrt_hz * c.gyro_bias_walk_rad_s2_sqrt_hz * dt_s;
  // One bad registration must not move the bias far: 0.5 deg of innovation is a residual bias of
  // ~2e-3 rad/s, a VN-100 turn-on bias that no static window removed.
  const double innovation =
      std::clamp(heading_innovation_rad, -kMaxBiasInnovation_rad, kMaxBiasInnovation_rad);
  const double yaw_rate =
      wrap_angle(heading_of(s.T_pred.linear()) - heading_of(T_world_radar_.linear())) / dt_s;
  // A bias along the up axis turns the world heading by its vertical component only.
  const Eigen::Matrix3d R_w_imu = R_world_base_imu(s.t0_us) * cfg_.T_base_imu.linear();
  const double h = c.yaw_bias_innovation_age_s * std::max(0.5, (R_w_imu * up_imu_).z());
  const Eigen::Vector2d H(-h, -h * yaw_rate);
  const double noise_rad = deg2rad(c.yaw_bias_innovation_sigma_deg);
  const Eigen::Vector2d PH = yaw_bias_cov_ * H;
  const Eigen::Vector2d K = PH / (H.dot(PH) + noise_rad * noise_rad);
  // The bias estimate is already applied to the gyro; the rate term is not.
  const Eigen::Vector2d step = K * (innovation - H(1) * yaw_rate_error_);
  yaw_bias_cov_ -= K * PH.transpose();
  yaw_bias_rad_s_ =
      std::clamp(yaw_bias_rad_s_ + step(0), -c.yaw_bias_max_rad_s, c.yaw_bias_max_rad_s);
  yaw_rate_error_ += step(1);
}

// Along-track acceleration for the gravity reference, from the registered positions of the IMU
// (imu_position) over the last imu.accel_window_s: the change of speed between the mean velocities
// of the window's two halves, along the direction of travel (along_track_acceleration).
// Differencing single scans would multiply the registration's few centimetres of jitter by 1 / dt^2
// (metres per second squared of noise); over a second it is about 0.1 m/s^2, and a start or stop
// lasts a few seconds.
void Odometry::update_along_track_accel(const Eigen::Vector3d* p_imu_world, std::int64_t t_us) {
  accel_along_track_world_.setZero();
  if (!p_imu_world) {
    track_.clear();  // a gap in the registered chain: start the window again
    return;
  }
  track_.push_back({t_us, *p_imu_world});
  const std::int64_t window_us = static_cast<std::int64_t>(cfg_.imu.accel_window_s * 1e6);
  while (track_.size() > 2 && track_.back().first - track_[1].first >= window_us)
    track_.pop_front();
  if (track_.size() < 3 || track_.back().first - track_.front().first < window_us / 2) return;
  const auto& a = track_.front();
  const auto& m = track_[track_.size() / 2];
  const auto& b = track_.back();
  const double t_am = double(m.first - a.first) * 1e-6, t_mb = double(b.first - m.first) * 1e-6;
  if (t_am <= 0 || t_mb <= 0) return;
  const Eigen::Vector3d v1 = (m.second - a.second) / t_am, v2 = (b.second - m.second) / t_mb;
  if (v2.norm() < kRestSpeed_m_s) return;
  accel_along_track_world_ = along_track_acceleration(v1, v2, 0.5 * (t_am + t_mb));
}

Eigen::Vector3d Odometry::imu_position(const Eigen::Isometry3d& T_world_radar) const {
  return T_world_radar * imu_in_radar();
}

Eigen::Vector3d Odometry::imu_in_radar() const {
  return (cfg_.T_base_radar.inverse() * cfg_.T_base_imu).translation();
}

// Velocity for the next prior and submap management (Sec. III): the deskewed scan is merged
// into the matched submap, or starts a new one beyond r_submap or theta_tilt.
void Odometry::update_submaps(ScanState& s, ScanDiagnostics& d) {
  check_prior(s, d);
  if (have_pose_) {
    const double dt = double(s.t0_us - t_prev_us_) * 1e-6;
    const bool registered =
        d.status != ScanStatus::kNoSubmap && d.status != ScanStatus::kRegistrationFailed;
    // Positions carried over an IMU gap (imu.gap_prior_translation) are not measurements:
    // the window of registered positions starts again after them. Differencing across the
    // switch back to registration gave 1.3-1.4 m/s^2 of along-track acceleration, just when
    // the recovery gain follows the accelerometer (the ramp's foot of the reliability run).
    // So is the translation of the first scan after a tilt reset (after_tilt_reset).
    const bool carried = (s.in_transition && carrying_gap_) || s.after_reset;
    const Eigen::Vector3d p_imu = imu_position(s.T_est);
    update_along_track_accel(registered && !carried ? &p_imu : nullptr, s.t0_us);
    if (d.status == ScanStatus::kNoSubmap) {
      // The paper's conservative reset: no registration, so the pose holds and v = 0.
      velocity_world_.setZero();
      velocity_point_in_radar_.setZero();
      registered_velocity_world_.setZero();
      velocity_known_ = false;
      s.T_est.translation() = T_world_radar_.translation();
    } else if (d.status == ScanStatus::kRegistrationFailed) {
      // The prior was used because the registration was rejected; the velocity that led
      // there is suspect, so start the next scan from rest rather than compounding it.
      velocity_world_.setZero();
      velocity_point_in_radar_.setZero();
      registered_velocity_world_.setZero();
      velocity_known_ = false;
    } else if (dt > 0) {
      registered_velocity_world_ = (p_imu - imu_position(T_world_radar_)) / dt;
      // The registered velocity of the point velocity_world_ belongs to (for the filter).
      const Eigen::Vector3d& r = velocity_point_in_radar_;
      const Eigen::Vector3d v_registered = (s.T_est * r - T_world_radar_ * r) / dt;
      // The filter needs a velocity to carry: the first registration, and the first after a
      // reset to rest or an IMU gap, set it directly (as the paper's prior does every scan).
      // An implausible acceleration means the attitude that removes gravity is off (after an
      // IMU gap across the foot of a ramp: 3.4 m/s^2 for seconds): the radar's velocity then.
      const bool plausible = s.imu_dv.norm() <= cfg_.imu.velocity_max_accel_m_s2 * dt;
      if (s.in_transition && s.imu_gap_s == 0 && plausible) {
        velocity_world_ += s.imu_dv;  // the registration's translation was the prior's
      } else if (velocity_filter() && velocity_known_ && s.imu_gap_s == 0 && plausible &&
                 (!cfg_.imu.velocity_at_imu || velocity_point_in_radar_ == imu_in_radar())) {
        const Eigen::Vector3d v_imu = velocity_world_ + s.imu_dv;
        const Eigen::Vector3d innovation = v_registered - v_imu;
        const double cap = cfg_.imu.velocity_huber_m_s;
        const double w = cap > 0 && innovation.norm() > cap ? cap / innovation.norm() : 1.0;
        velocity_world_ = v_imu + cfg_.imu.velocity_gain * w * innovation;
      } else if (velocity_filter() && cfg_.imu.velocity_at_imu) {
        // The accelerometer's velocity changes are the IMU's: so is the velocity they add to.
        velocity_world_ = registered_velocity_world_;
        velocity_point_in_radar_ = imu_in_radar();
      } else {
        velocity_world_ = (s.T_est.translation() - T_world_radar_.translation()) / dt;
        velocity_point_in_radar_.setZero();
      }
      velocity_known_ = true;
      if (cfg_.imu.source == OrientationSource::kNone)
        yaw_rate_ =
            wrap_angle(heading_of(s.T_est.linear()) - heading_of(T_world_radar_.linear())) / dt;
    }
  }
  std::vector<Eigen::Vector3d> merged;
  merged.reserve(s.points.size());
  for (const auto& p : s.points) merged.push_back(p.p);
  // What the scans over an IMU gap insert may be undone (after_tilt_reset).
  if (cfg_.imu.gap_heading_from_map && over_gap(s)) submaps_.begin_checkpoint();
  d.inserted_submap = submaps_.insert(s.submap, s.T_est, merged);
  last_submap_id_ = d.inserted_submap;
  d.submaps = static_cast<int>(submaps_.size());
  T_world_radar_ = s.T_est;
  t_prev_us_ = s.t0_us;
  have_pose_ = true;
  if (!velocity_known_) in_transition_ = false;
  // What a tilt transition looks back on (the window and the lookback before it) and the tilt
  // aid's window, plus margin.
  const auto keep_us = static_cast<std::int64_t>(
      (std::max({cfg_.imu.transition_window_s + std::max(2.0, cfg_.imu.transition_lookback_s + 0.5),
                 cfg_.imu.tilt_aid_window_s + 0.5})) *
      1e6);
  if (cfg_.imu.source == OrientationSource::kMadgwick) {
    past_scans_.push_back({s.t0_us, s.T_est.translation(), imu_position(s.T_est), s.in_transition});
    while (past_scans_.size() > 2 && past_scans_.front().t_us < t_prev_us_ - keep_us)
      past_scans_.pop_front();
  }
  // Keep the accelerometer's velocity changes from just before this scan on (and over the
  // span a tilt transition looks back).
  const std::int64_t keep_from_us = t_prev_us_ - keep_us;
  while (imu_dv_.size() > 2 && imu_dv_[1].first <= keep_from_us) imu_dv_.pop_front();
}

}  // namespace tiro
