#include "tiro/core/types.hpp"

namespace tiro {

std::string azimuth_rows_problem(const PolarScan& scan) {
  const std::size_t rows = scan.azimuth_t_us.size();
  if (scan.encoder.size() != rows)
    return std::to_string(scan.encoder.size()) + " encoder counts for " + std::to_string(rows) +
           " azimuth timestamps";
  for (std::size_t a = 0; a < rows; ++a) {
    if (scan.encoder[a] >= scan.encoder_per_rev)
      return "row " + std::to_string(a) + ": encoder count " + std::to_string(scan.encoder[a]) +
             " >= " + std::to_string(scan.encoder_per_rev) + " per revolution";
    if (a > 0 && scan.azimuth_t_us[a] <= scan.azimuth_t_us[a - 1])
      return "row " + std::to_string(a) + ": azimuth timestamp " +
             std::to_string(scan.azimuth_t_us[a]) + " is not after the previous row's (" +
             std::to_string(scan.azimuth_t_us[a - 1]) + "): unsorted or duplicate";
  }
  return "";
}

void set_azimuths_from_encoder(PolarScan& scan) {
  scan.azimuth_rad.resize(scan.encoder.size());
  for (std::size_t a = 0; a < scan.encoder.size(); ++a)
    scan.azimuth_rad[a] = encoder_to_azimuth_rad(scan.encoder[a], scan.encoder_per_rev);
}

}  // namespace tiro
