// YAML form of tiro::OdometryConfig and the method presets (`tiro run --method NAME`).
// Parameter meanings, units, ranges and reasons are documented on the structs in src/tiro/core.
#pragma once

#include <string>
#include <vector>

#include "tiro/baselines/cfear.hpp"
#include "tiro/baselines/orora.hpp"
#include "tiro/core/odometry.hpp"
#include "tiro/io/frame_tree.hpp"
#include "tiro/io/yaml_visit.hpp"

namespace tiro::io {

inline const EnumNames<RobustKernel> kKernelNames = {{"none", RobustKernel::kNone},
                                                     {"huber", RobustKernel::kHuber},
                                                     {"cauchy", RobustKernel::kCauchy}};

template <typename V>
void visit_odometry_config(OdometryConfig& c, V& v) {
  v.section("imu", [&](auto& s) {
    s.field_enum("orientation_source", c.imu.source,
                 EnumNames<OrientationSource>{{"madgwick", OrientationSource::kMadgwick},
                                              {"gyro_z", OrientationSource::kGyroZ},
                                              {"none", OrientationSource::kNone}});
    s.field("time_offset_ms", c.imu.time_offset_ms);
    s.field("static_window_s", c.imu.static_window_s);
    s.field("madgwick_beta", c.imu.madgwick_beta);
    s.field("recovery_tilt_deg", c.imu.recovery_tilt_deg);
    s.field("recovery_average_s", c.imu.recovery_average_s);
    s.field("tilt_aid_window_s", c.imu.tilt_aid_window_s);
    s.field("tilt_aid_min_m_s2", c.imu.tilt_aid_min_m_s2);
    s.field("unknown_bias_gain", c.imu.unknown_bias_gain);
    s.field("compensate_acceleration", c.imu.compensate_acceleration);
    s.field("accel_window_s", c.imu.accel_window_s);
    s.field("accel_lowpass_s", c.imu.accel_lowpass_s);
    s.field("velocity_gain", c.imu.velocity_gain);
    s.field("velocity_huber_m_s", c.imu.velocity_huber_m_s);
    s.field("velocity_at_imu", c.imu.velocity_at_imu);
    s.field("transition_tilt_deg", c.imu.transition_tilt_deg);
    s.field("transition_window_s", c.imu.transition_window_s);
    s.field("transition_lookback_s", c.imu.transition_lookback_s);
    s.field_enum("transition_fit_frame", c.imu.transition_fit_frame,
                 EnumNames<TransitionFitFrame>{{"world", TransitionFitFrame::kWorld},
                                               {"vehicle", TransitionFitFrame::kVehicle}});
    s.field("transition_max_s", c.imu.transition_max_s);
    s.field("transition_gap_wait_s", c.imu.transition_gap_wait_s);
    s.field("velocity_max_accel_m_s2", c.imu.velocity_max_accel_m_s2);
    s.field("max_static_gyro_std_rad_s", c.imu.max_static_gyro_std_rad_s);
    s.field("max_static_accel_std_m_s2", c.imu.max_static_accel_std_m_s2);
    s.field("moving_start_check_s", c.imu.moving_start_check_s);
    s.field("rest_window_s", c.imu.rest_window_s);
    s.field("max_gap_s", c.imu.max_gap_s);
    s.field("gap_yaw_sigma_deg_per_s", c.imu.gap_yaw_sigma_deg_per_s);
    s.field("gap_prior_translation", c.imu.gap_prior_translation);
    s.field("gap_heading_from_map", c.imu.gap_heading_from_map);
    s.field("gap_heading_translation_sigma_m", c.imu.gap_heading_translation_sigma_m);
    s.field("max_static_radar_motion_m", c.imu.max_static_radar_motion_m);
    s.field("online_yaw_bias", c.imu.online_yaw_bias);
    s.field("gyro_noise_density_rad_s_sqrt_hz", c.imu.gyro_noise_density_rad_s_sqrt_hz);
    s.field("gyro_bias_walk_rad_s2_sqrt_hz", c.imu.gyro_bias_walk_rad_s2_sqrt_hz);
    s.field("yaw_bias_innovation_age_s", c.imu.yaw_bias_innovation_age_s);
    s.field("yaw_bias_innovation_sigma_deg", c.imu.yaw_bias_innovation_sigma_deg);
    s.field("yaw_rate_error_sigma", c.imu.yaw_rate_error_sigma);
    s.field("yaw_bias_max_rad_s", c.imu.yaw_bias_max_rad_s);
  });
  v.section("features", [&](auto& s) {
    s.field("k", c.features.k);
    s.field("r_min_m", c.features.r_min_m);
    s.field("r_max_m", c.features.r_max_m);
    s.field("tau_raw", c.features.tau_raw);
    s.field("peaks_only", c.features.peaks_only);
  });
  v.section("deskew", [&](auto& s) {
    s.field("rotation", c.deskew.rotation);
    s.field("translation", c.deskew.translation);
    s.field("translation_passes", c.deskew.translation_passes);
  });
  v.section("tilt_filter", [&](auto& s) {
    s.field("enabled", c.tilt_filter.enabled);
    s.field("gamma_m", c.tilt_filter.gamma_m);
    s.field("tau_tilt", c.tilt_filter.tau_tilt);
    s.field("cauchy_weights", c.tilt_filter.cauchy_weights);
  });
  v.section("submaps", [&](auto& s) {
    s.field("r_submap_m", c.submaps.r_submap_m);
    s.field("theta_tilt_deg", c.submaps.theta_tilt_deg);
    s.field("tilt_proximity", c.submaps.tilt_proximity);
    s.field("max_submaps", c.submaps.max_submaps);
    s.field("fallback_radius_m", c.submaps.fallback_radius_m);
    s.field("sticky", c.submaps.sticky);
    s.field("young_submap_scans", c.submaps.young_submap_scans);
    s.field("young_submap_prior_sigma_m", c.submaps.young_submap_prior_sigma_m);
    s.field("young_submap_check_s", c.submaps.young_submap_check_s);
    s.field("young_submap_max_prior_error_m_s", c.submaps.young_submap_max_prior_error_m_s);
    s.field("fallback_prior_translation", c.submaps.fallback_prior_translation);
    s.field_enum("on_no_submap", c.on_no_submap,
                 EnumNames<NoSubmapPolicy>{
                     {"reset_velocity", NoSubmapPolicy::kResetVelocity},
                     {"nearest_with_tilt_filter", NoSubmapPolicy::kNearestWithTiltFilter}});
  });
  v.section("registration", [&](auto& s) {
    s.field("voxel_m", c.icp.voxel_m);
    s.field("knn", c.icp.knn);
    s.field("max_correspondence_m", c.icp.max_correspondence_m);
    s.field_enum("kernel", c.icp.kernel, kKernelNames);
    s.field("kernel_scale_m", c.icp.kernel_scale_m);
    s.field("prior_term", c.icp.prior_term);
    s.field("point_sigma_m", c.icp.point_sigma_m);
    s.field("prior_sigma_m", c.icp.prior_sigma_m);
    s.field("prior_sigma_yaw_deg", c.icp.prior_sigma_yaw_deg);
    s.field("reuse_correspondences", c.icp.reuse_correspondences);
    s.field("max_iterations", c.icp.max_iterations);
    s.field("converged_translation_m", c.icp.converged_translation_m);
    s.field("converged_rotation_rad", c.icp.converged_rotation_rad);
    s.field("min_correspondences", c.icp.min_correspondences);
    s.field("max_correction_m", c.icp.max_correction_m);
    s.field("max_correction_deg", c.icp.max_correction_deg);
  });
}

template <typename V>
void visit_cfear_config(CfearConfig& c, V& v) {
  v.section("cfear", [&](auto& s) {
    s.field("k", c.features.k);
    s.field("z_min", c.features.tau_raw);
    s.field("r_min_m", c.features.r_min_m);
    s.field("r_max_m", c.features.r_max_m);
    s.field("resolution_m", c.resolution_m);
    s.field("min_points", c.min_points);
    s.field("keyframes", c.keyframes);
    s.field("keyframe_distance_m", c.keyframe_distance_m);
    s.field("keyframe_rotation_deg", c.keyframe_rotation_deg);
    s.field_enum("kernel", c.kernel, kKernelNames);
    s.field("kernel_scale_m", c.kernel_scale_m);
    s.field("max_iterations", c.max_iterations);
    s.field("deskew_passes", c.deskew_passes);
  });
}
void load_cfear_config(const std::string& path, CfearConfig& cfg);
std::string cfear_config_yaml(const CfearConfig& cfg);

template <typename V>
void visit_orora_config(OroraConfig& c, V& v) {
  v.section("orora", [&](auto& s) {
    s.field("cart_resolution_m", c.cart_resolution_m);
    s.field("cart_range_m", c.cart_range_m);
    s.field("min_intensity", c.min_intensity);
    s.field("fast_threshold", c.orb.fast_threshold);
    s.field("max_features", c.orb.max_features);
    s.field("match_ratio", c.match_ratio);
    s.field("max_hamming", c.max_hamming);
    s.field("noise_bound_m", c.robust.noise_bound_m);
    s.field("gnc_factor", c.robust.gnc_factor);
    s.field("gnc_max_iterations", c.robust.gnc_max_iterations);
    s.field("min_inliers", c.min_inliers);
    s.field("max_correction_m", c.max_correction_m);
    s.field("max_correction_deg", c.max_correction_deg);
  });
}
void load_orora_config(const std::string& path, OroraConfig& cfg);
std::string orora_config_yaml(const OroraConfig& cfg);

/// Methods of `tiro run --method`: the paper's method, its ablations and the RT&R-style prior.
std::vector<std::string> odometry_method_names();
/// Preset for a method name; throws ConfigError for an unknown one.
OdometryConfig odometry_preset(const std::string& method);
/// Applies a user YAML on top of `cfg` (unknown keys and bad values throw).
void load_odometry_config(const std::string& path, OdometryConfig& cfg);
std::string odometry_config_yaml(const OdometryConfig& cfg);
/// Checks ranges; throws ConfigError naming the key.
void validate(const OdometryConfig& cfg);
/// Extrinsics from the frame tree: base_link -> navtech and base_link -> vectornav.
void set_extrinsics(OdometryConfig& cfg, const FrameTree& tree,
                    const std::string& radar_frame = "navtech",
                    const std::string& imu_frame = "vectornav",
                    const std::string& base_frame = "base_link");

}  // namespace tiro::io
