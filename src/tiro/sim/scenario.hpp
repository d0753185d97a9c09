// Scenarios: the path, terrain shaping and object placement of `red`, `orange` and `quarry`,
// for a season and a seed. Every number is a field of ScenarioConfig so a user can override it
// from YAML (see config/scenarios/*.yaml and load_scenario_yaml).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiro/sim/world.hpp"

namespace tiro::sim {

enum class Season { kSummer, kFall, kWinter, kSpring };
Season parse_season(const std::string& s);
std::string to_string(Season s);

/// The quarry's shape. The tilt it produces is held to what the paper measured on the real
/// FoMo runs (|pitch| up to 30 deg, |roll| up to 8 deg, up to 13 deg of pitch and 4 deg of roll
/// between consecutive scans); SimTilt.* checks the simulated maxima against those numbers.
struct QuarryConfig {
  bool enabled = false;
  double start_s_m = 0;    ///< arclength where the quarry section starts on the path
  double approach_m = 20;  ///< flat lead-in at the top
  double downhill_slope_deg = 26;
  double downhill_length_m = 17;
  double floor_length_m = 30;
  double ditch_depth_m = 0.32;  ///< creek ditch across the floor
  double ditch_width_m = 1.6;
  /// Horizontal run of each bank (smoothstep). It sets the pitch change across the ditch:
  /// 0.5 m gave 16-22 deg between scans, beyond the paper's 13; 1.2 m gives 9-12.
  double ditch_bank_m = 1.2;
  double uphill_slope_deg = 5;
  double uphill_length_m = 95;
  /// Lateral slope on the uphill (roll and lateral slip). 9 deg with 0.2 m bumps rolled the
  /// vehicle to 15-18 deg, twice the paper's 8; 3.5 deg with 0.15 m bumps gives 8.4-10.4.
  double cross_slope_deg = 3.5;
  double bump_amplitude_m = 0.15;  ///< rough floor and uphill: fast roll changes
  double wall_offset_m = 13;       ///< quarry walls rise beyond this lateral distance
  double rocks_per_100m = 60;
};

struct ScenarioConfig {
  std::string name = "red";
  Season season = Season::kSummer;
  std::uint64_t seed = 1;
  // Path
  double loop_length_m = 300;  ///< red: rounded rectangle; orange: wavy closed loop
  bool closed_loop = true;
  double road_half_width_m = 2.5;
  // Vehicle motion (Clearpath Warthog-like skid-steer)
  double static_start_s = 10;
  double max_speed_m_s = 1.6;
  double quarry_speed_m_s = 1.3;
  /// Driver: the cruise speed wanders along the path as exp(sigma * n(s)), n a smooth unit-std
  /// process whose autocorrelation falls to 1/e over speed_variation_length_m. The three real
  /// FoMo ground truths in the fixtures give a log-speed std of 0.33-0.44 while moving (turns
  /// and stops included) and 1/e lengths of 14-40 m; a fixed target gave 0.19. 0 disables it.
  /// Range 0-0.5.
  double speed_variation_sigma = 0.3;
  double speed_variation_length_m = 25;
  double max_accel_m_s2 = 0.4;
  double max_lateral_accel_m_s2 = 0.5;
  double track_m = 1.08;
  double wheelbase_m = 0.92;
  double base_height_m = 1.114;  ///< base_link above the wheel contact plane (FoMo footprint)
  double slip_turn_gain = 0.25;  ///< body-vs-track angle per m/s^2 of lateral acceleration, rad
  double slip_slope_gain = 0.9;  ///< body-vs-track angle per unit sin(cross slope), rad
  double attitude_smoothing_s = 0.03;  ///< suspension: Gaussian smoothing of the attitude
  // Terrain
  double hill_amplitude_m = 0.0;
  double hill_wavelength_m = 150;
  double roughness_m = 0.02;
  double cell_m = 0.5;
  double margin_m = 110;  ///< terrain beyond the path bounding box (radar range)
  // Objects
  int buildings = 12;
  int parked_cars = 40;
  int poles = 30;
  double trees_per_100m2_corridor = 0.0;  ///< density between corridor_inner and corridor_outer
  double trees_per_100m2_sparse = 0.0;    ///< density farther out
  double urban_trees_per_100m = 16.0;
  double corridor_inner_m = 5, corridor_outer_m = 30;
  double rocks_per_100m = 0.0;
  // Season
  double snow_depth_m = 0.0;  ///< filled from the season unless set (winter up to 1 m)
  double snowbank_height_m = 0.0;
  double snowbank_offset_m = 3.6;
  QuarryConfig quarry;
};

/// Defaults of a named scenario for a season (red, orange, quarry). Throws std::invalid_argument.
ScenarioConfig default_scenario(const std::string& name, Season season, std::uint64_t seed);

/// A sampled planar path: arclength, position, heading, curvature.
struct Path {
  std::vector<double> s, x, y, heading, curvature;
  bool closed = true;
  double length() const { return s.empty() ? 0 : s.back(); }
};
Path make_path(const ScenarioConfig& cfg);

/// Builds terrain (with season) and objects around the path.
World make_world(const ScenarioConfig& cfg, const Path& path);

}  // namespace tiro::sim
