// FoMo session folder:
//   <session>/navtech/<t_us>.png   polar scans, t_us = first azimuth's time
//   <session>/vectornav.csv        VN-100, 200 Hz (see imu_csv.hpp for columns)
//   <session>/xsens.csv            MTi-30, same columns
//   <session>/gt.txt               TUM, position only (quaternion 0 0 0 1)
//   <session>/calib/transforms.json
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/io/frame_tree.hpp"
#include "tiro/io/polar_png.hpp"

namespace tiro::io {

class FomoSessionReader {
 public:
  /// Lists navtech/*.png (sorted by the stamp in the name). Throws InputError if the folder or
  /// navtech/ is missing, a PNG name is not a microsecond stamp, or two names share a stamp.
  explicit FomoSessionReader(const std::string& session_dir, PolarLayout layout = fomo_layout());

  const std::string& root() const { return root_; }
  std::size_t num_scans() const { return scans_.size(); }
  std::int64_t scan_stamp_us(std::size_t i) const { return scans_[i].first; }
  const std::string& scan_path(std::size_t i) const { return scans_[i].second; }
  /// Decodes scan i. Every scan must have the width of the first one.
  PolarScan read_scan(std::size_t i) const;

  std::string imu_path(const std::string& sensor = "vectornav") const;
  std::vector<ImuSample> read_imu(const std::string& sensor = "vectornav") const;
  bool has_ground_truth() const;
  Trajectory read_ground_truth() const;
  /// calib/transforms.json, or transforms.json at the session root.
  FrameTree read_calibration() const;
  bool has_calibration() const;

 private:
  std::string root_;
  PolarLayout layout_;
  std::vector<std::pair<std::int64_t, std::string>> scans_;
};

class FomoSessionWriter {
 public:
  /// Creates the folder layout (session_dir, navtech/, calib/).
  explicit FomoSessionWriter(const std::string& session_dir, int png_compression_level = 3);
  const std::string& root() const { return root_; }
  void write_scan(const PolarScan& scan) const;  ///< navtech/<scan.t_us>.png
  void write_imu(const std::vector<ImuSample>& samples,
                 const std::string& sensor = "vectornav") const;
  /// gt.txt as FoMo has it: positions with identity orientation.
  void write_ground_truth(const Trajectory& trajectory) const;
  void write_calibration(const FrameTree& tree) const;

 private:
  std::string root_;
  int level_;
};

}  // namespace tiro::io
