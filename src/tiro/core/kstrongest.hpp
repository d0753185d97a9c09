// k-strongest feature extraction (Adolfsson et al., CFEAR): per azimuth, the k strongest
// returns above tau_raw within [r_min, r_max]. Each point keeps its row's azimuth and time.
#pragma once

#include <cstdint>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro {

/// Upper bound on KStrongestConfig::k (the per-row top list lives on the stack).
inline constexpr int kMaxK = 100;

struct KStrongestConfig {
  /// Returns kept per azimuth. Default 10 (paper Table I); range 1..kMaxK (100). More points help
  /// sparse scenes but add clutter and ICP time.
  int k = 10;
  /// Near-field cut, metres. Default 5 (Table I): removes the vehicle and antenna ringing.
  double r_min_m = 5.0;
  /// Far cut, metres. Default 100 (Table I); up to the sensor's range (~300 m for FoMo).
  double r_max_m = 100.0;
  /// Raw 8-bit intensity threshold, strictly above. Default 60 (Table I); 0..255.
  int tau_raw = 60;
  /// false (default): the k strongest BINS, as CFEAR's k-strongest does (neighbouring bins of
  /// one wide return may all be kept). true: only local maxima along range (one per peak),
  /// the other reading of the paper's "k high intensity peaks".
  bool peaks_only = false;
};

/// A return in the radar frame: (r cos az, r sin az, 0) at its azimuth's timestamp.
struct RadarPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::int64_t t_us = 0;
  float intensity = 0;
};

std::vector<RadarPoint> extract_k_strongest(const PolarScan& scan, const KStrongestConfig& cfg);

}  // namespace tiro
