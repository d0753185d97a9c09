#include "tiro/core/odometry.hpp"

#include <chrono>
#include <cmath>

#include "tiro/core/geometry.hpp"

namespace tiro {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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
}

void Odometry::add_imu(const ImuSample& s) {
  if (cfg_.imu.source == OrientationSource::kNone) return;
  if (imu_ready_) {
    integrate(s);
    return;
  }
  startup_.push_back(s);
  const double span_s = double(s.t_us - startup_.front().t_us) * 1e-6;
  if (span_s >= cfg_.imu.static_window_s) initialise_imu();
}

void Odometry::initialise_imu() {
  const auto est = estimate_static_window(startup_, cfg_.imu.static_window_s);
  bias_ = cfg_.imu.static_window_s > 0 ? est.gyro_bias_rad_s : Eigen::Vector3d::Zero();
  if (cfg_.imu.static_window_s > 0 && est.gyro_std_rad_s > cfg_.imu.max_static_gyro_std_rad_s)
    warnings_.push_back("static window does not look static: gyro std " +
                        std::to_string(est.gyro_std_rad_s) +
                        " rad/s; the gyro bias estimate is unreliable");
  const Eigen::Vector3d a0 =
      cfg_.imu.static_window_s > 0 ? est.mean_accel_m_s2 : startup_.front().accel_m_s2;
  madgwick_.set_orientation(tilt_from_accel(a0));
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
  last_imu_us_ = s.t_us;
  const Eigen::Vector3d w = s.gyro_rad_s - bias_;
  if (cfg_.imu.source == OrientationSource::kMadgwick) {
    madgwick_.update(w, s.accel_m_s2, dt);
    attitude_.push(s.t_us, madgwick_.orientation());
  } else {
    // RT&R-style single-axis assumption: the body z rate is taken as the world yaw rate.
    gyro_yaw_ += (cfg_.T_base_imu.linear() * w).z() * dt;
    attitude_.push(s.t_us,
                   Eigen::Quaterniond(Eigen::AngleAxisd(gyro_yaw_, Eigen::Vector3d::UnitZ())));
  }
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

Eigen::Matrix3d Odometry::R_world_radar(std::int64_t t_us) const {
  return rot_z(yaw_correction_) * R_world_base_imu(t_us) * cfg_.T_base_radar.linear();
}

ScanResult Odometry::add_scan(const PolarScan& scan) {
  const auto t_start = Clock::now();
  ScanResult out;
  ScanDiagnostics& d = out.diag;
  const Eigen::Isometry3d T_radar_base = cfg_.T_base_radar.inverse();

  auto t = Clock::now();
  const auto features = extract_k_strongest(scan, cfg_.features);
  d.features = static_cast<int>(features.size());
  d.ms_features = ms_since(t);
  const std::int64_t t0_scan = scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.front();

  if (!imu_ready_) {
    // Inside the static window: the vehicle is at rest at the origin by assumption.
    d.status = ScanStatus::kImuNotReady;
    Eigen::Isometry3d T_w_base = Eigen::Isometry3d::Identity();
    if (!startup_.empty()) {
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      for (const auto& s : startup_) a += s.accel_m_s2;
      if (cfg_.imu.source == OrientationSource::kMadgwick)
        T_w_base.linear() =
            tilt_from_accel(a).toRotationMatrix() * cfg_.T_base_imu.linear().transpose();
    }
    out.pose = {t0_scan * 1e-6, T_w_base};
    d.ms_total = ms_since(t_start);
    return out;
  }

  // 3-D deskew to the earliest azimuth.
  t = Clock::now();
  std::int64_t t0 = t0_scan;
  const auto rot = [this](std::int64_t tt) { return R_world_radar(tt); };
  auto points = deskew_points(features, rot, velocity_world_, cfg_.deskew, &t0);
  if (points.empty()) t0 = t0_scan;
  d.ms_deskew = ms_since(t);

  // Prediction: constant velocity for translation, IMU for rotation.
  Eigen::Isometry3d T_pred = Eigen::Isometry3d::Identity();
  T_pred.linear() = R_world_radar(t0);
  if (have_pose_) {
    T_pred.translation() =
        T_world_radar_.translation() + velocity_world_ * (double(t0 - t_prev_us_) * 1e-6);
  } else {
    T_pred.translation() = -(T_pred.linear() * T_radar_base.translation());  // body at the origin
  }

  t = Clock::now();
  Submap* submap = submaps_.lookup(T_pred, last_submap_id_);
  bool fallback = false;
  if (!submap && have_pose_ && cfg_.on_no_submap == NoSubmapPolicy::kNearestWithTiltFilter) {
    submap = submaps_.lookup_fallback(T_pred);
    fallback = submap != nullptr;
  }
  d.ms_lookup = ms_since(t);

  Eigen::Isometry3d T_est = T_pred;
  if (!submap) {
    d.status = ScanStatus::kNoSubmap;
    if (have_pose_) {
      velocity_world_.setZero();
      T_est.translation() = T_world_radar_.translation();
    }
  } else {
    d.matched_submap = submap->id;
    const Eigen::Isometry3d T_sub_pred = submap->T_world_anchor.inverse() * T_pred;
    const Eigen::Matrix3d& R_sub_scan = T_sub_pred.linear();
    const double yaw0 = heading_of(R_sub_scan);
    const Eigen::Matrix3d R_tilt = rot_z(-yaw0) * R_sub_scan;  // roll/pitch part of q_r
    Eigen::Isometry2d prediction = Eigen::Isometry2d::Identity();
    prediction.linear() = Eigen::Rotation2Dd(yaw0).toRotationMatrix();
    prediction.translation() = T_sub_pred.translation().head<2>();
    Eigen::Isometry2d guess = prediction;
    const PointIndex2D& target = submap->search_index();
    d.submap_points = static_cast<int>(target.points().size());
    const int passes =
        cfg_.deskew.translation && have_pose_ ? std::max(1, cfg_.deskew.translation_passes) : 1;
    IcpResult icp;
    for (int pass = 0; pass < passes; ++pass) {
      if (pass > 0) {
        // Re-deskew with the velocity this scan's registration implies (see DeskewConfig).
        const Eigen::Vector2d xy = icp.T_target_source.translation();
        const Eigen::Vector3d p_world =
            submap->T_world_anchor * Eigen::Vector3d(xy.x(), xy.y(), T_sub_pred.translation().z());
        const double dt = double(t0 - t_prev_us_) * 1e-6;
        if (dt <= 0) break;
        const Eigen::Vector3d v = (p_world - T_world_radar_.translation()) / dt;
        points = deskew_points(features, rot, v, cfg_.deskew, &t0);
        guess = icp.T_target_source;
      }
      auto t_pass = Clock::now();
      const auto filtered = apply_tilt_filter(points, R_sub_scan, cfg_.tilt_filter);
      d.after_tilt_filter = static_cast<int>(filtered.points.size());
      VoxelGrid2D grid(cfg_.icp.voxel_m);
      for (std::size_t i = 0; i < filtered.points.size(); ++i)
        grid.add((R_tilt * filtered.points[i].p).head<2>(), filtered.weights[i]);
      const auto source = grid.centroids();
      const auto weights = grid.mean_weights();
      d.source_voxels = static_cast<int>(source.size());
      d.ms_filter += ms_since(t_pass);
      t_pass = Clock::now();
      icp = register_icp_2d(source, weights, target, guess, cfg_.icp, &prediction);
      d.ms_icp += ms_since(t_pass);
      if (!icp.success) break;
    }
    d.icp_iterations = icp.iterations;
    d.icp_correspondences = icp.correspondences;
    d.icp_rmse_m = icp.rmse_m;
    if (!icp.success) {
      d.status = ScanStatus::kRegistrationFailed;
      d.failure = icp.failure;
    } else {
      if (fallback) d.status = ScanStatus::kRegisteredFallback;
      // Lift the 2-D result back to 6-DoF. x, y come from the registration in the submap
      // plane; z is chosen so that the displacement since the previous scan lies in the
      // vehicle's own plane (mean of the previous and current radar normals): a ground vehicle
      // moves along its chassis plane, which on a 28 deg slope is far from the submap's plane.
      Eigen::Isometry3d T_sub_scan = Eigen::Isometry3d::Identity();
      const double yaw = angle_of(icp.T_target_source);
      T_sub_scan.linear() = rot_z(yaw) * R_tilt;
      const Eigen::Vector2d xy = icp.T_target_source.translation();
      double z = 0.0;
      if (have_pose_) {
        const Eigen::Isometry3d T_sub_prev = submap->T_world_anchor.inverse() * T_world_radar_;
        const Eigen::Vector3d n =
            (T_sub_scan.linear().col(2) + T_sub_prev.linear().col(2)).normalized();
        const Eigen::Vector3d p = T_sub_prev.translation();
        z = std::abs(n.z()) > 0.3
                ? p.z() - (n.x() * (xy.x() - p.x()) + n.y() * (xy.y() - p.y())) / n.z()
                : 0.0;
      }
      T_sub_scan.translation() << xy, z;
      const Eigen::Isometry3d T_icp = submap->T_world_anchor * T_sub_scan;
      const double dyaw = wrap_angle(heading_of(T_icp.linear()) - heading_of(T_pred.linear()));
      if (cfg_.imu.source == OrientationSource::kNone) {
        T_est = T_icp;
      } else {
        // Heading from the registration, roll/pitch from the IMU.
        yaw_correction_ = wrap_angle(yaw_correction_ + dyaw);
        T_est.linear() = R_world_radar(t0);
      }
      T_est.translation() = T_icp.translation();
    }
  }

  t = Clock::now();
  if (have_pose_) {
    const double dt = double(t0 - t_prev_us_) * 1e-6;
    if (d.status == ScanStatus::kRegistrationFailed) {
      // The prior was used because the registration was rejected; the velocity that led
      // there is suspect, so start the next scan from rest rather than compounding it.
      velocity_world_.setZero();
    } else if (dt > 0 && d.status != ScanStatus::kNoSubmap) {
      velocity_world_ = (T_est.translation() - T_world_radar_.translation()) / dt;
      if (cfg_.imu.source == OrientationSource::kNone)
        yaw_rate_ =
            wrap_angle(heading_of(T_est.linear()) - heading_of(T_world_radar_.linear())) / dt;
    }
  }
  std::vector<Eigen::Vector3d> merged;
  merged.reserve(points.size());
  for (const auto& p : points) merged.push_back(p.p);
  d.inserted_submap = submaps_.insert(submap, T_est, merged);
  last_submap_id_ = d.inserted_submap;
  d.submaps = static_cast<int>(submaps_.size());
  T_world_radar_ = T_est;
  t_prev_us_ = t0;
  have_pose_ = true;
  d.ms_update = ms_since(t);

  out.pose = {t0 * 1e-6, T_est * T_radar_base};
  d.ms_total = ms_since(t_start);
  return out;
}

}  // namespace tiro
