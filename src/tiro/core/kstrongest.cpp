#include "tiro/core/kstrongest.hpp"

#include <algorithm>
#include <cmath>

namespace tiro {

std::vector<RadarPoint> extract_k_strongest(const PolarScan& scan, const KStrongestConfig& cfg) {
  std::vector<RadarPoint> out;
  if (scan.num_bins <= 0 || cfg.k <= 0) return out;
  const double res = scan.range_resolution_m, off = scan.range_offset_m;
  const int first = std::max(0, static_cast<int>(std::ceil((cfg.r_min_m - off) / res)));
  const int last =
      std::min(scan.num_bins - 1, static_cast<int>(std::floor((cfg.r_max_m - off) / res)));
  out.reserve(scan.num_azimuths() * cfg.k);
  // Candidates packed as (intensity << 16 | (0xFFFF - bin)) so one integer sort orders by
  // intensity, then nearer bin first: deterministic on ties.
  std::vector<std::uint32_t> cand;
  cand.reserve(last - first + 1);
  for (std::size_t a = 0; a < scan.num_azimuths(); ++a) {
    const std::uint8_t* row = scan.row(a);
    cand.clear();
    for (int b = first; b <= last; ++b) {
      const int v = row[b];
      if (v <= cfg.tau_raw) continue;
      if (cfg.peaks_only &&
          ((b > 0 && row[b - 1] > v) || (b + 1 < scan.num_bins && row[b + 1] >= v)))
        continue;
      cand.push_back((std::uint32_t(v) << 16) | (0xFFFFu - std::uint32_t(b)));
    }
    const std::size_t keep = std::min<std::size_t>(cfg.k, cand.size());
    std::partial_sort(cand.begin(), cand.begin() + keep, cand.end(), std::greater<>());
    const double c = std::cos(scan.azimuth_rad[a]), s = std::sin(scan.azimuth_rad[a]);
    for (std::size_t i = 0; i < keep; ++i) {
      const int b = 0xFFFF - static_cast<int>(cand[i] & 0xFFFFu);
      const double r = b * res + off;
      out.push_back(
          {Eigen::Vector3d(r * c, r * s, 0.0), scan.azimuth_t_us[a], float(cand[i] >> 16)});
    }
  }
  return out;
}

}  // namespace tiro
