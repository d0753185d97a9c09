// Plain data types shared by the estimation core, the readers and the simulator.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace tiro {

/// One rotating-radar sweep in polar form, as the sensor delivers it.
/// Row a holds azimuth a: its own timestamp, encoder count and num_bins intensities.
struct PolarScan {
  std::int64_t t_us = 0;                   ///< stamp of the scan (FoMo: the first azimuth's time)
  std::vector<std::int64_t> azimuth_t_us;  ///< per-row timestamp, microseconds
  std::vector<std::uint16_t> encoder;      ///< per-row encoder count
  std::vector<double> azimuth_rad;         ///< encoder / encoder_per_rev * 2 pi
  std::vector<std::uint8_t> row_flag;      ///< byte 10 of each row (0 in FoMo, 255 valid in Oxford)
  std::vector<std::uint8_t> intensity;     ///< num_azimuths x num_bins, row-major
  int num_bins = 0;
  double range_resolution_m = 0.0438;  ///< range of bin i = i * resolution + offset
  double range_offset_m = 0.0;
  int encoder_per_rev = 5600;

  std::size_t num_azimuths() const { return azimuth_t_us.size(); }
  const std::uint8_t* row(std::size_t a) const {
    return intensity.data() + a * static_cast<std::size_t>(num_bins);
  }
  std::uint8_t* row(std::size_t a) {
    return intensity.data() + a * static_cast<std::size_t>(num_bins);
  }
  double range_of_bin_m(int bin) const { return bin * range_resolution_m + range_offset_m; }
};

/// Azimuth of an encoder count. Every reader and the simulator use this one expression, so a scan
/// streamed from the simulator and the same scan read back from disk agree to the last bit.
inline double encoder_to_azimuth_rad(int encoder, int encoder_per_rev) {
  return encoder * (2.0 * 3.14159265358979323846 / encoder_per_rev);
}

/// The first thing wrong with a scan's rows, or "" when nothing is: one timestamp and one encoder
/// count per row, every count below encoder_per_rev, timestamps strictly increasing. The readers
/// and the Python binding report it with the file or argument the scan came from.
std::string azimuth_rows_problem(const PolarScan& scan);

/// azimuth_rad from the encoder counts (encoder_to_azimuth_rad), one per row.
void set_azimuths_from_encoder(PolarScan& scan);

/// One IMU measurement in the IMU's own frame.
struct ImuSample {
  std::int64_t t_us = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  ///< angular rate
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  ///< specific force (+g on z at rest)
};

/// A timestamped 6-DoF pose T_world_body.
struct StampedPose {
  double t_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
};
using Trajectory = std::vector<StampedPose>;

}  // namespace tiro
