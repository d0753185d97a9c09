// Rotating FMCW radar (Navtech CIR-304-H as configured in FoMo), rendered by ray casting the
// 3-D world: each azimuth from its own pose, a horizontal beam of several rays and a vertical
// beam pattern, power from range, incidence and material, speckle, receiver noise, range
// spread/sidelobes, optional multipath ghost and Doppler range shift, 8-bit quantisation.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/sim/vehicle.hpp"
#include "tiro/sim/world.hpp"

namespace tiro::sim {

struct RadarModelConfig {
  int azimuths = 400;
  double rotation_hz = 4.0;
  int encoder_per_rev = 5600;
  int bins = 6848;
  double bin_m = 0.0438;
  /// Rays are cast to this range; bins beyond hold receiver noise only (cheap).
  double simulated_range_m = 100.0;
  double horizontal_beam_deg = 1.8;
  int horizontal_rays = 3;
  /// Vertical beam: rays at these elevations (deg, above the scan plane), weighted by a
  /// Gaussian main lobe of this half-power beam width. A wide-enough fan brings the ground into
  /// view when the vehicle pitches down and loses low features when it pitches up.
  std::vector<double> elevation_offsets_deg = {-4.0, -2.0, 0.0, 2.0, 4.0};
  double vertical_hpbw_deg = 4.0;
  /// Ground is a distributed target: a ray that meets the terrain at grazing angle g lights a
  /// range interval of about r * (elevation spacing) / tan(g) (capped), filled with speckled
  /// clutter at this level relative to a point return of the same material.
  double ground_clutter_db = 2.0;
  double ground_extent_max_m = 25.0;
  /// Receiver compression: counts above the knee approach knee + headroom (the real scan
  /// peaks at ~158).
  double compression_knee_counts = 95.0;
  double compression_headroom_counts = 70.0;
  /// Returned power = scale * reflectivity * beam gain * cos(incidence) / r^exponent, in units
  /// of the noise power; converted with db_per_count (Navtech: 0.5 dB per 8-bit step).
  double power_scale = 1.6e11;
  double range_exponent = 4.0;
  double db_per_count = 0.5;
  double noise_floor_counts = 28.0;       ///< median noise level at 0 m
  double noise_floor_slope_per_m = 0.04;  ///< fall of the floor with range
  double noise_floor_min_counts = 12.0;
  double noise_std_counts = 9.0;
  double noise_correlation_bins = 1.5;  ///< range correlation of the noise (FFT windowing)
  double spread_sigma_bins = 2.5;       ///< main-lobe width of a point return
  double sidelobe_db = -28.0;           ///< range sidelobe level
  int sidelobe_bins = 25;
  double leakage_counts = 45.0;  ///< near-field antenna leakage at 0 m
  double leakage_range_m = 1.5;
  bool speckle = true;
  bool multipath_ghost = false;  ///< a weak double-bounce copy at twice the range
  double multipath_db = -22.0;
  bool doppler_shift = false;  ///< FMCW range shift beta * radial velocity
  double doppler_beta_s = 0.049;
  double timestamp_jitter_us = 20.0;
};

class RadarRenderer {
 public:
  RadarRenderer(const World& world, RadarModelConfig cfg, std::uint64_t seed);
  /// Renders scan `index` whose first azimuth is at t_start_s (simulation time); stamps are
  /// t0_us + time. Each azimuth uses the radar pose at its own time.
  PolarScan render(const GroundTruth& gt, const Eigen::Isometry3d& T_base_radar, double t_start_s,
                   std::int64_t t0_us, std::uint64_t index) const;
  const RadarModelConfig& config() const { return cfg_; }

 private:
  const World& world_;
  RadarModelConfig cfg_;
  std::uint64_t seed_;
  std::vector<float> noise_bank_;    ///< correlated unit-variance noise
  std::vector<float> floor_;         ///< per-bin noise floor + leakage
  std::vector<float> kernel_;        ///< range spread kernel, centred
  std::vector<float> speckle_bank_;  ///< unit-mean exponential samples for clutter bins
  double elevation_step_rad_ = 0.035;
  struct Ray {
    double az_offset, elev, weight;
  };
  std::vector<Ray> rays_;
};

}  // namespace tiro::sim
