// YAML form of the simulator configuration (scenario, radar, IMU): a user-written file overrides
// the named scenario's defaults; unknown keys are rejected.
#pragma once

#include <string>

#include "tiro/io/yaml_visit.hpp"
#include "tiro/sim/simulator.hpp"

namespace tiro::sim {

template <typename V>
void visit_simulator_config(SimulatorConfig& c, V& v) {
  auto& s = c.scenario;
  v.section("scenario", [&](auto& y) {
    y.field("loop_length_m", s.loop_length_m);
    y.field("road_half_width_m", s.road_half_width_m);
    y.field("static_start_s", s.static_start_s);
    y.field("max_speed_m_s", s.max_speed_m_s);
    y.field("quarry_speed_m_s", s.quarry_speed_m_s);
    y.field("speed_variation_sigma", s.speed_variation_sigma);
    y.field("speed_variation_length_m", s.speed_variation_length_m);
    y.field("max_accel_m_s2", s.max_accel_m_s2);
    y.field("max_lateral_accel_m_s2", s.max_lateral_accel_m_s2);
    y.field("track_m", s.track_m);
    y.field("wheelbase_m", s.wheelbase_m);
    y.field("base_height_m", s.base_height_m);
    y.field("slip_turn_gain", s.slip_turn_gain);
    y.field("slip_slope_gain", s.slip_slope_gain);
    y.field("attitude_smoothing_s", s.attitude_smoothing_s);
    y.field("hill_amplitude_m", s.hill_amplitude_m);
    y.field("hill_wavelength_m", s.hill_wavelength_m);
    y.field("roughness_m", s.roughness_m);
    y.field("cell_m", s.cell_m);
    y.field("buildings", s.buildings);
    y.field("parked_cars", s.parked_cars);
    y.field("poles", s.poles);
    y.field("trees_per_100m2_corridor", s.trees_per_100m2_corridor);
    y.field("trees_per_100m2_sparse", s.trees_per_100m2_sparse);
    y.field("urban_trees_per_100m", s.urban_trees_per_100m);
    y.field("rocks_per_100m", s.rocks_per_100m);
    y.field("snow_depth_m", s.snow_depth_m);
    y.field("snowbank_height_m", s.snowbank_height_m);
    y.field("snowbank_offset_m", s.snowbank_offset_m);
    y.section("quarry", [&](auto& q) {
      q.field("enabled", s.quarry.enabled);
      q.field("start_s_m", s.quarry.start_s_m);
      q.field("downhill_slope_deg", s.quarry.downhill_slope_deg);
      q.field("downhill_length_m", s.quarry.downhill_length_m);
      q.field("floor_length_m", s.quarry.floor_length_m);
      q.field("ditch_depth_m", s.quarry.ditch_depth_m);
      q.field("ditch_width_m", s.quarry.ditch_width_m);
      q.field("ditch_bank_m", s.quarry.ditch_bank_m);
      q.field("uphill_slope_deg", s.quarry.uphill_slope_deg);
      q.field("uphill_length_m", s.quarry.uphill_length_m);
      q.field("cross_slope_deg", s.quarry.cross_slope_deg);
      q.field("bump_amplitude_m", s.quarry.bump_amplitude_m);
      q.field("wall_offset_m", s.quarry.wall_offset_m);
      q.field("rocks_per_100m", s.quarry.rocks_per_100m);
    });
  });
  v.section("radar", [&](auto& r) {
    r.field("azimuths", c.radar.azimuths);
    r.field("rotation_hz", c.radar.rotation_hz);
    r.field("encoder_per_rev", c.radar.encoder_per_rev);
    r.field("bins", c.radar.bins);
    r.field("bin_m", c.radar.bin_m);
    r.field("simulated_range_m", c.radar.simulated_range_m);
    r.field("horizontal_beam_deg", c.radar.horizontal_beam_deg);
    r.field("horizontal_rays", c.radar.horizontal_rays);
    r.field("elevation_offsets_deg", c.radar.elevation_offsets_deg);
    r.field("vertical_hpbw_deg", c.radar.vertical_hpbw_deg);
    r.field("ground_clutter_db", c.radar.ground_clutter_db);
    r.field("ground_extent_max_m", c.radar.ground_extent_max_m);
    r.field("compression_knee_counts", c.radar.compression_knee_counts);
    r.field("compression_headroom_counts", c.radar.compression_headroom_counts);
    r.field("power_scale", c.radar.power_scale);
    r.field("range_exponent", c.radar.range_exponent);
    r.field("noise_floor_counts", c.radar.noise_floor_counts);
    r.field("noise_floor_slope_per_m", c.radar.noise_floor_slope_per_m);
    r.field("noise_floor_min_counts", c.radar.noise_floor_min_counts);
    r.field("noise_std_counts", c.radar.noise_std_counts);
    r.field("noise_correlation_bins", c.radar.noise_correlation_bins);
    r.field("spread_sigma_bins", c.radar.spread_sigma_bins);
    r.field("sidelobe_db", c.radar.sidelobe_db);
    r.field("sidelobe_bins", c.radar.sidelobe_bins);
    r.field("leakage_counts", c.radar.leakage_counts);
    r.field("leakage_range_m", c.radar.leakage_range_m);
    r.field("speckle", c.radar.speckle);
    r.field("multipath_ghost", c.radar.multipath_ghost);
    r.field("multipath_db", c.radar.multipath_db);
    r.field("doppler_shift", c.radar.doppler_shift);
    r.field("doppler_beta_s", c.radar.doppler_beta_s);
    r.field("timestamp_jitter_us", c.radar.timestamp_jitter_us);
  });
  v.section("imu", [&](auto& i) {
    i.field("noise", c.imu.enabled);
    i.field("gyro_noise_density", c.imu.gyro_noise_density);
    i.field("gyro_random_walk", c.imu.gyro_random_walk);
    i.field("accel_noise_density", c.imu.accel_noise_density);
    i.field("accel_random_walk", c.imu.accel_random_walk);
    i.field("gyro_turn_on_bias_std_rad_s", c.imu.gyro_turn_on_bias_std_rad_s);
    i.field("accel_turn_on_bias_std_m_s2", c.imu.accel_turn_on_bias_std_m_s2);
    i.field("time_offset_ms", c.imu.time_offset_ms);
  });
  v.field("max_duration_s", c.max_duration_s);
  v.field("max_distance_m", c.max_distance_m);
}

/// Defaults of the named scenario, then the user's YAML (if any) on top.
SimulatorConfig make_simulator_config(const std::string& scenario, const std::string& season,
                                      std::uint64_t seed, const std::string& yaml_path = "");
std::string simulator_config_yaml(const SimulatorConfig& cfg);

}  // namespace tiro::sim
