#include "tiro/io/polar_png.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "tiro/io/error.hpp"

namespace tiro::io {

PolarLayout fomo_layout() { return PolarLayout{}; }

PolarLayout oxford_layout() {
  PolarLayout l;
  l.range_resolution_m = 0.0432;
  l.expected_bins = 3768;
  return l;
}

PolarLayout boreas_layout(std::int64_t scan_t_us) {
  PolarLayout l;
  l.range_resolution_m = scan_t_us < 1632182400LL * 1000000LL ? 0.0596 : 0.04381;
  l.range_offset_m = -0.31;
  l.zero_below_m = 2.5;
  l.expected_bins = 3360;
  l.stamp_is_middle_azimuth = true;
  return l;
}

PolarScan polar_scan_from_image(GrayImage img, const PolarLayout& layout, const std::string& name) {
  if (img.width <= kPolarHeaderBytes)
    throw InputError(name, "width " + std::to_string(img.width) +
                               " leaves no range bins after the 11-byte row header");
  const int bins = img.width - kPolarHeaderBytes;
  if (layout.expected_bins > 0 && bins != layout.expected_bins)
    throw InputError(name, "width " + std::to_string(img.width) + " gives " + std::to_string(bins) +
                               " range bins, expected " + std::to_string(layout.expected_bins));
  PolarScan scan;
  const std::size_t rows = img.height;
  scan.num_bins = bins;
  scan.range_resolution_m = layout.range_resolution_m;
  scan.range_offset_m = layout.range_offset_m;
  scan.encoder_per_rev = layout.encoder_per_rev;
  scan.azimuth_t_us.resize(rows);
  scan.encoder.resize(rows);
  scan.row_flag.resize(rows);
  const int zero_bins =
      layout.zero_below_m > 0
          ? std::min(bins,
                     static_cast<int>(std::ceil((layout.zero_below_m - layout.range_offset_m) /
                                                layout.range_resolution_m)))
          : 0;
  for (std::size_t a = 0; a < rows; ++a) {
    const std::uint8_t* r = &img.pixels[a * img.width];
    std::uint64_t t = 0;
    std::memcpy(&t, r, 8);  // little-endian host (x86-64, aarch64)
    if (t > static_cast<std::uint64_t>(INT64_MAX))
      throw InputError(name, "row " + std::to_string(a) + ": timestamp out of range");
    scan.azimuth_t_us[a] = static_cast<std::int64_t>(t);
    std::memcpy(&scan.encoder[a], r + 8, 2);
    scan.row_flag[a] = r[10];
  }
  if (const std::string problem = azimuth_rows_problem(scan); !problem.empty())
    throw InputError(name, problem);
  set_azimuths_from_encoder(scan);
  // Intensities are the image without the 11 header bytes of each row: compact in place
  // (row a moves left by 11 * (a + 1) bytes, so earlier rows are never overwritten early).
  for (std::size_t a = 0; a < rows; ++a) {
    std::uint8_t* dst = img.pixels.data() + a * bins;
    std::memmove(dst, img.pixels.data() + a * img.width + kPolarHeaderBytes, bins);
    if (zero_bins > 0) std::memset(dst, 0, zero_bins);
  }
  img.pixels.resize(rows * bins);
  scan.intensity = std::move(img.pixels);
  if (rows == 0) throw InputError(name, "scan has no rows");
  scan.t_us = layout.stamp_is_middle_azimuth ? scan.azimuth_t_us[rows / 2] : scan.azimuth_t_us[0];
  return scan;
}

PolarScan read_polar_png(const std::string& path, const PolarLayout& layout) {
  return polar_scan_from_image(decode_png_gray8(read_file_bytes(path), path), layout, path);
}

GrayImage polar_scan_to_image(const PolarScan& scan) {
  GrayImage img;
  img.width = scan.num_bins + kPolarHeaderBytes;
  img.height = static_cast<int>(scan.num_azimuths());
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height);
  for (std::size_t a = 0; a < scan.num_azimuths(); ++a) {
    std::uint8_t* r = &img.pixels[a * img.width];
    const std::uint64_t t = static_cast<std::uint64_t>(scan.azimuth_t_us[a]);
    std::memcpy(r, &t, 8);
    std::memcpy(r + 8, &scan.encoder[a], 2);
    r[10] = a < scan.row_flag.size() ? scan.row_flag[a] : 0;
    std::memcpy(r + kPolarHeaderBytes, scan.row(a), scan.num_bins);
  }
  return img;
}

void write_polar_png(const std::string& path, const PolarScan& scan, int level) {
  write_file_bytes(path, encode_png_gray8(polar_scan_to_image(scan), level));
}

}  // namespace tiro::io
