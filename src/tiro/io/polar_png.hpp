// Navtech polar scans stored as PNG rows: bytes 0-7 LE uint64 timestamp (us), 8-9 LE uint16
// encoder count, 10 a flag byte, 11.. intensities. One layout per dataset family.
#pragma once

#include <cstdint>
#include <string>

#include "tiro/core/types.hpp"
#include "tiro/io/png.hpp"

namespace tiro::io {

constexpr int kPolarHeaderBytes = 11;

struct PolarLayout {
  double range_resolution_m = 0.0438;  ///< FoMo CIR-304-H
  double range_offset_m = 0.0;         ///< FoMo states 0; Boreas subtracts 0.31 m
  double zero_below_m = 0.0;           ///< Boreas zeroes returns closer than 2.5 m
  int encoder_per_rev = 5600;
  int expected_bins = 0;                 ///< 0 accepts any width; otherwise width must be 11 + this
  bool stamp_is_middle_azimuth = false;  ///< Boreas names files by the middle azimuth's time
};

PolarLayout fomo_layout();
PolarLayout oxford_layout();  ///< 3768 bins, 0.0432 m (the SDK's value), flag 255 = valid
/// Boreas: 3360 bins; 0.0596 m before 2021-09-21 (unix 1632182400 s), 0.04381 m after.
PolarLayout boreas_layout(std::int64_t scan_t_us);

/// Interprets a decoded PNG as a polar scan. Throws InputError (naming `name`) on a width that
/// leaves no bins or mismatches layout.expected_bins, encoder counts >= encoder_per_rev, or row
/// timestamps that are not strictly increasing.
PolarScan polar_scan_from_image(GrayImage image, const PolarLayout& layout,
                                const std::string& name);
PolarScan read_polar_png(const std::string& path, const PolarLayout& layout);

/// Inverse of polar_scan_from_image (the row flag byte is written as stored in the scan).
GrayImage polar_scan_to_image(const PolarScan& scan);
void write_polar_png(const std::string& path, const PolarScan& scan, int compression_level = 3);

}  // namespace tiro::io
