#include "tiro/io/odometry_config.hpp"

namespace tiro::io {

std::vector<std::string> odometry_method_names() {
  return {"tiro",           "tiro-tilt-filter",     "tiro-nearest-submap",
          "tiro-no-deskew", "tiro-rotation-deskew", "radar-only",
          "gyro-prior"};
}

OdometryConfig odometry_preset(const std::string& m) {
  OdometryConfig c;
  if (m == "tiro") return c;
  if (m == "tiro-tilt-filter") {
    // The paper's tilt filter (Eq. 1, Table I), off in tiro's defaults (TiltFilterConfig).
    c.tilt_filter.enabled = true;
  } else if (m == "tiro-nearest-submap") {
    c.submaps.tilt_proximity = false;
  } else if (m == "tiro-no-deskew") {
    c.deskew.rotation = false;
    c.deskew.translation = false;
  } else if (m == "tiro-rotation-deskew") {
    // The paper's own deskew: rotation from the IMU only, translation left as future work.
    c.deskew.translation = false;
  } else if (m == "radar-only") {
    c.imu.source = OrientationSource::kNone;
    c.tilt_filter.enabled = false;
    c.submaps.tilt_proximity = false;
    // No gyro: the yaw prior is a constant yaw rate, less certain than a gyro's yaw change.
    // 0.3 deg per sweep was chosen on one red run (red summer seed 1: 0.35 % RTE; 1 deg gave
    // 7.1 %, prior as initial guess only 8.4 %): without a rate prior the radar-only heading
    // wanders in the simulated streets.
    c.icp.prior_sigma_yaw_deg = 0.3;
  } else if (m == "gyro-prior") {
    // RT&R-style: heading prior from the z-axis gyro alone; flat-world assumption otherwise.
    // Its deskew stays rotation-only: with tiro's translational deskew it scored worse on
    // flat red (KITTI 2-D median of seeds 1-3: 0.29 -> 0.35 %) and on the independent quarry
    // summer (0.53 -> 0.58 %), better only in the independent ditch (0.96 -> 0.90 %), so the
    // baseline keeps the setting that is better for it (docs/benchmark.md, session 10).
    c.deskew.translation = false;
    c.imu.source = OrientationSource::kGyroZ;
    // The z-gyro's integral is not the world heading once the vehicle rolls or pitches (the
    // flat-world assumption of the baseline), so its yaw prior is not held to the gyro's own
    // noise: 0.05 deg per sweep, the value tiro used before its 0.005 (see IcpConfig).
    c.icp.prior_sigma_yaw_deg = 0.05;
    c.tilt_filter.enabled = false;
    c.submaps.tilt_proximity = false;
  } else {
    std::string names;
    for (const auto& n : odometry_method_names()) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError("unknown method '" + m + "' (expected one of: " + names + ")");
  }
  return c;
}

void load_odometry_config(const std::string& path, OdometryConfig& cfg) {
  load_yaml_config(path, cfg,
                   [](OdometryConfig& c, YamlLoader& v) { visit_odometry_config(c, v); });
  try {
    validate(cfg);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

std::string odometry_config_yaml(const OdometryConfig& cfg) {
  return dump_yaml_config(cfg,
                          [](OdometryConfig& c, YamlDumper& v) { visit_odometry_config(c, v); });
}

void load_cfear_config(const std::string& path, CfearConfig& cfg) {
  load_yaml_config(path, cfg, [](CfearConfig& c, YamlLoader& v) { visit_cfear_config(c, v); });
}

std::string cfear_config_yaml(const CfearConfig& cfg) {
  return dump_yaml_config(cfg, [](CfearConfig& c, YamlDumper& v) { visit_cfear_config(c, v); });
}

void load_orora_config(const std::string& path, OroraConfig& cfg) {
  load_yaml_config(path, cfg, [](OroraConfig& c, YamlLoader& v) { visit_orora_config(c, v); });
  if (cfg.cart_resolution_m <= 0 || cfg.cart_range_m <= 4 * cfg.cart_resolution_m ||
      cfg.robust.noise_bound_m <= 0 || cfg.min_inliers < 3 || cfg.orb.max_features < 1)
    throw ConfigError(path +
                      ": invalid orora configuration (cart_resolution_m > 0, cart_range_m "
                      "> 4 pixels, noise_bound_m > 0, min_inliers >= 3, max_features >= 1)");
}

std::string orora_config_yaml(const OroraConfig& cfg) {
  return dump_yaml_config(cfg, [](OroraConfig& c, YamlDumper& v) { visit_orora_config(c, v); });
}

void validate(const OdometryConfig& c) {
  auto req = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("invalid configuration: " + what);
  };
  req(c.features.k >= 1 && c.features.k <= kMaxK, "features.k must be in 1..100");
  req(c.features.r_min_m >= 0 && c.features.r_max_m > c.features.r_min_m,
      "features: need 0 <= r_min_m < r_max_m");
  req(c.features.tau_raw >= 0 && c.features.tau_raw <= 255, "features.tau_raw must be in 0..255");
  req(c.imu.static_window_s >= 0, "imu.static_window_s must be >= 0");
  req(c.imu.accel_lowpass_s >= 0 && c.imu.accel_lowpass_s <= 1,
      "imu.accel_lowpass_s must be in 0..1");
  req(c.imu.accel_window_s >= 0.5 && c.imu.accel_window_s <= 5,
      "imu.accel_window_s must be in 0.5..5");
  req(c.imu.velocity_gain >= 0.05 && c.imu.velocity_gain <= 1,
      "imu.velocity_gain must be in 0.05..1");
  req(c.imu.velocity_huber_m_s >= 0 && c.imu.velocity_huber_m_s <= 10,
      "imu.velocity_huber_m_s must be in 0..10");
  req(c.imu.transition_tilt_deg >= 0 && c.imu.transition_tilt_deg <= 45,
      "imu.transition_tilt_deg must be in 0..45");
  req(c.imu.transition_window_s >= 0.1 && c.imu.transition_window_s <= 5,
      "imu.transition_window_s must be in 0.1..5");
  req(c.imu.transition_lookback_s == 0 ||
          (c.imu.transition_lookback_s >= 0.5 && c.imu.transition_lookback_s <= 10),
      "imu.transition_lookback_s must be 0 or in 0.5..10");
  req(c.imu.transition_max_s >= 0 && c.imu.transition_max_s <= 60,
      "imu.transition_max_s must be in 0..60");
  req(c.imu.transition_gap_wait_s >= 0 && c.imu.transition_gap_wait_s <= 60,
      "imu.transition_gap_wait_s must be in 0..60");
  req(c.imu.velocity_max_accel_m_s2 >= 0.5 && c.imu.velocity_max_accel_m_s2 <= 20,
      "imu.velocity_max_accel_m_s2 must be in 0.5..20");
  req(c.imu.madgwick_beta >= 0 && c.imu.madgwick_beta <= 10, "imu.madgwick_beta must be in 0..10");
  req(c.imu.recovery_average_s >= 0 && c.imu.recovery_average_s <= 60,
      "imu.recovery_average_s must be in 0..60");
  req(c.imu.tilt_aid_window_s == 0 ||
          (c.imu.tilt_aid_window_s >= 3 && c.imu.tilt_aid_window_s <= 60),
      "imu.tilt_aid_window_s must be 0 (off) or in 3..60");
  req(c.imu.tilt_aid_min_m_s2 >= 0 && c.imu.tilt_aid_min_m_s2 <= 2,
      "imu.tilt_aid_min_m_s2 must be in 0..2");
  req(c.imu.recovery_tilt_deg >= 0.5 && c.imu.recovery_tilt_deg <= 45,
      "imu.recovery_tilt_deg must be in 0.5..45");
  req(c.imu.unknown_bias_gain >= 0 && c.imu.unknown_bias_gain <= 0.1,
      "imu.unknown_bias_gain must be in 0..0.1");
  req(c.tilt_filter.gamma_m > 0, "tilt_filter.gamma_m must be > 0");
  req(c.tilt_filter.tau_tilt > 0 && c.tilt_filter.tau_tilt <= 1,
      "tilt_filter.tau_tilt must be in (0, 1]");
  req(c.submaps.r_submap_m > 0, "submaps.r_submap_m must be > 0");
  req(c.submaps.theta_tilt_deg > 0, "submaps.theta_tilt_deg must be > 0");
  req(c.submaps.max_submaps >= 1, "submaps.max_submaps must be >= 1");
  req(c.submaps.young_submap_scans >= 0, "submaps.young_submap_scans must be >= 0");
  req(c.submaps.young_submap_prior_sigma_m > 0, "submaps.young_submap_prior_sigma_m must be > 0");
  req(c.submaps.young_submap_check_s >= 0, "submaps.young_submap_check_s must be >= 0");
  req(c.submaps.young_submap_max_prior_error_m_s > 0,
      "submaps.young_submap_max_prior_error_m_s must be > 0");
  req(c.submaps.fallback_radius_m >= c.submaps.r_submap_m,
      "submaps.fallback_radius_m must be >= submaps.r_submap_m");
  req(c.deskew.translation_passes >= 1 && c.deskew.translation_passes <= 5,
      "deskew.translation_passes must be in 1..5");
  req(c.icp.voxel_m > 0, "registration.voxel_m must be > 0");
  req(c.icp.knn >= 1 && c.icp.knn <= 16, "registration.knn must be in 1..16");
  req(c.icp.max_correspondence_m > 0, "registration.max_correspondence_m must be > 0");
  req(c.icp.kernel_scale_m > 0, "registration.kernel_scale_m must be > 0");
  req(c.icp.point_sigma_m > 0 && c.icp.prior_sigma_m > 0 && c.icp.prior_sigma_yaw_deg > 0,
      "registration.point_sigma_m, prior_sigma_m and prior_sigma_yaw_deg must be > 0");
  req(c.icp.max_iterations >= 1 && c.icp.max_iterations <= 1000,
      "registration.max_iterations must be in 1..1000");
  req(c.icp.converged_translation_m > 0 && c.icp.converged_rotation_rad > 0,
      "registration.converged_translation_m and converged_rotation_rad must be > 0");
  req(c.icp.min_correspondences >= 3, "registration.min_correspondences must be >= 3");
  req(c.icp.max_correction_m > 0 && c.icp.max_correction_m <= 100,
      "registration.max_correction_m must be in (0, 100]");
  req(c.icp.max_correction_deg > 0 && c.icp.max_correction_deg <= 180,
      "registration.max_correction_deg must be in (0, 180]");
  req(c.imu.max_static_gyro_std_rad_s > 0, "imu.max_static_gyro_std_rad_s must be > 0");
  req(c.imu.max_static_accel_std_m_s2 >= 0.01 && c.imu.max_static_accel_std_m_s2 <= 5,
      "imu.max_static_accel_std_m_s2 must be in 0.01..5");
  req(c.imu.moving_start_check_s >= 0.2, "imu.moving_start_check_s must be >= 0.2");
  req(c.imu.rest_window_s >= 0.5 && c.imu.rest_window_s <= 60,
      "imu.rest_window_s must be in 0.5..60");
  req(c.imu.max_static_radar_motion_m >= 0.05 && c.imu.max_static_radar_motion_m <= 5,
      "imu.max_static_radar_motion_m must be in 0.05..5");
  req(c.imu.max_gap_s > 0 && c.imu.max_gap_s <= 10, "imu.max_gap_s must be in (0, 10]");
  req(std::abs(c.imu.time_offset_ms) <= 1000, "imu.time_offset_ms must be in -1000..1000");
  req(c.imu.gap_yaw_sigma_deg_per_s >= 0.01 && c.imu.gap_yaw_sigma_deg_per_s <= 30,
      "imu.gap_yaw_sigma_deg_per_s must be in 0.01..30");
  req(c.imu.gap_heading_translation_sigma_m >= 0.1 && c.imu.gap_heading_translation_sigma_m <= 10,
      "imu.gap_heading_translation_sigma_m must be in 0.1..10");
  req(c.imu.gyro_noise_density_rad_s_sqrt_hz >= 1e-6 &&
          c.imu.gyro_noise_density_rad_s_sqrt_hz <= 1e-2,
      "imu.gyro_noise_density_rad_s_sqrt_hz must be in 1e-6..1e-2");
  req(c.imu.gyro_bias_walk_rad_s2_sqrt_hz >= 1e-8 && c.imu.gyro_bias_walk_rad_s2_sqrt_hz <= 1e-3,
      "imu.gyro_bias_walk_rad_s2_sqrt_hz must be in 1e-8..1e-3");
  req(c.imu.yaw_bias_innovation_age_s >= 0.5 && c.imu.yaw_bias_innovation_age_s <= 60,
      "imu.yaw_bias_innovation_age_s must be in 0.5..60");
  req(c.imu.yaw_bias_innovation_sigma_deg >= 0.001 && c.imu.yaw_bias_innovation_sigma_deg <= 1,
      "imu.yaw_bias_innovation_sigma_deg must be in 0.001..1");
  req(c.imu.yaw_rate_error_sigma >= 1e-4 && c.imu.yaw_rate_error_sigma <= 0.1,
      "imu.yaw_rate_error_sigma must be in 0.0001..0.1");
  req(c.imu.yaw_bias_max_rad_s >= 1e-4 && c.imu.yaw_bias_max_rad_s <= 0.1,
      "imu.yaw_bias_max_rad_s must be in 0.0001..0.1");
  req(c.features.r_max_m <= 10000, "features.r_max_m must be <= 10000");
  req(c.icp.voxel_m <= 100 && c.tilt_filter.gamma_m <= 1000 && c.submaps.r_submap_m <= 10000,
      "registration.voxel_m <= 100, tilt_filter.gamma_m <= 1000, submaps.r_submap_m <= 10000");
}

void set_extrinsics(OdometryConfig& cfg, const FrameTree& tree, const std::string& radar,
                    const std::string& imu, const std::string& base) {
  try {
    cfg.T_base_radar = tree.lookup(base, radar);
    if (tree.has_frame(imu)) cfg.T_base_imu = tree.lookup(base, imu);
  } catch (const std::out_of_range& e) {
    throw ConfigError(std::string("calibration: ") + e.what());
  }
}

}  // namespace tiro::io
