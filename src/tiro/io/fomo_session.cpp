#include "tiro/io/fomo_session.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "tiro/io/error.hpp"
#include "tiro/io/imu_csv.hpp"
#include "tiro/io/stamped_files.hpp"
#include "tiro/io/trajectory_io.hpp"

namespace fs = std::filesystem;

namespace tiro::io {

FomoSessionReader::FomoSessionReader(const std::string& dir, PolarLayout layout)
    : root_(dir), layout_(layout) {
  if (!fs::is_directory(dir)) throw InputError(dir, "session folder does not exist");
  const fs::path radar_dir = fs::path(dir) / "navtech";
  if (!fs::is_directory(radar_dir)) throw InputError(radar_dir.string(), "missing radar folder");
  scans_ = list_stamped_files(radar_dir.string(), ".png");
  if (layout_.expected_bins == 0) {
    // Fix the width from the first scan's IHDR so later scans are checked against it.
    const auto head = read_file_bytes(scans_[0].second);
    const auto first = decode_png_gray8(head, scans_[0].second);
    layout_.expected_bins = first.width - kPolarHeaderBytes;
    if (layout_.expected_bins <= 0)
      throw InputError(scans_[0].second, "width " + std::to_string(first.width) +
                                             " leaves no range bins after the 11-byte row header");
  }
}

PolarScan FomoSessionReader::read_scan(std::size_t i) const {
  const auto& [name_t_us, path] = scans_.at(i);
  PolarScan scan = read_polar_png(path, layout_);
  // The file name is the scan's stamp (FoMo: the first azimuth's time).
  require_stamp_matches_name(scan, name_t_us, path, 0.5);
  return scan;
}

std::string FomoSessionReader::imu_path(const std::string& sensor) const {
  return (fs::path(root_) / (sensor + ".csv")).string();
}

std::vector<ImuSample> FomoSessionReader::read_imu(const std::string& sensor) const {
  const std::string p = imu_path(sensor);
  if (!fs::exists(p)) throw InputError(p, "missing IMU file");
  return read_imu_csv(p);
}

bool FomoSessionReader::has_ground_truth() const { return fs::exists(fs::path(root_) / "gt.txt"); }

Trajectory FomoSessionReader::read_ground_truth() const {
  return read_trajectory((fs::path(root_) / "gt.txt").string(), TrajectoryFormat::kTum);
}

bool FomoSessionReader::has_calibration() const {
  return fs::exists(fs::path(root_) / "calib" / "transforms.json") ||
         fs::exists(fs::path(root_) / "transforms.json");
}

FrameTree FomoSessionReader::read_calibration() const {
  fs::path p = fs::path(root_) / "calib" / "transforms.json";
  if (!fs::exists(p)) p = fs::path(root_) / "transforms.json";
  if (!fs::exists(p))
    throw InputError((fs::path(root_) / "calib" / "transforms.json").string(),
                     "missing calibration");
  return read_transforms_json(p.string());
}

FomoSessionWriter::FomoSessionWriter(const std::string& dir, int level)
    : root_(dir), level_(level) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "navtech", ec);
  fs::create_directories(fs::path(dir) / "calib", ec);
  if (!fs::is_directory(fs::path(dir) / "navtech"))
    throw InputError(dir, "cannot create session folder: " + ec.message());
}

void FomoSessionWriter::write_scan(const PolarScan& scan) const {
  write_polar_png((fs::path(root_) / "navtech" / (std::to_string(scan.t_us) + ".png")).string(),
                  scan, level_);
}

void FomoSessionWriter::write_imu(const std::vector<ImuSample>& s,
                                  const std::string& sensor) const {
  write_imu_csv((fs::path(root_) / (sensor + ".csv")).string(), s);
}

void FomoSessionWriter::write_ground_truth(const Trajectory& traj) const {
  Trajectory positions = traj;
  for (auto& p : positions) p.T_world_body.linear().setIdentity();
  write_trajectory((fs::path(root_) / "gt.txt").string(), positions, TrajectoryFormat::kTum);
}

void FomoSessionWriter::write_calibration(const FrameTree& tree) const {
  write_transforms_json((fs::path(root_) / "calib" / "transforms.json").string(), tree);
}

}  // namespace tiro::io
