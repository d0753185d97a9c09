#include "tiro/io/polar_datasets.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "tiro/core/geometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/stamped_files.hpp"
#include "tiro/io/text_table.hpp"

namespace fs = std::filesystem;

namespace tiro::io {
namespace {

std::string folder_name(const std::string& root) {
  return fs::path(root).lexically_normal().filename().string();
}

}  // namespace

Eigen::Isometry3d read_matrix4_txt(const std::string& path) {
  TableFormat f;
  f.delimiter = ' ';
  f.columns = 4;
  const auto rows = read_numeric_table(path, f);
  if (rows.size() != 4)
    throw InputError(path,
                     "expected 4 rows of a 4x4 transform, found " + std::to_string(rows.size()));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = rows[r].values[c];
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw InputError(path, "last row is not 0 0 0 1", rows[3].line);
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      std::abs(R.determinant() - 1) > 1e-3)
    throw InputError(path, "the 3x3 block is not a rotation (orthonormal, determinant 1)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalise: calibration files carry 6-8 digits.
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

BoreasSource::BoreasSource(const std::string& dir) : root_(dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "sequence folder does not exist");
  scans_ = list_stamped_files((fs::path(dir) / "radar").string(), ".png");
  const auto calib = fs::path(dir) / "calib";
  const Eigen::Isometry3d T_applanix_lidar =
      read_matrix4_txt((calib / "T_applanix_lidar.txt").string());
  const Eigen::Isometry3d T_radar_lidar = read_matrix4_txt((calib / "T_radar_lidar.txt").string());
  calib_ = FrameTree({{"base_link", "navtech", T_applanix_lidar * T_radar_lidar.inverse()}});
}

std::string BoreasSource::name() const { return folder_name(root_); }

PolarScan BoreasSource::scan(std::size_t i) const {
  const auto& [name_t_us, path] = scans_.at(i);
  PolarScan s = read_polar_png(path, boreas_layout(name_t_us));
  require_stamp_matches_name(s, name_t_us, path, 0.5);
  return s;
}

Trajectory read_boreas_radar_poses(const std::string& path, const Eigen::Isometry3d& T_radar_base) {
  TableFormat f;
  f.columns = 13;
  f.header = true;
  const auto rows = read_numeric_table(path, f);
  require_increasing_time(path, rows);
  Trajectory gt;
  for (const auto& r : rows) {
    const auto& v = r.values;
    StampedPose p;
    p.t_s = v[0] * 1e-6;
    Eigen::Isometry3d T_enu_radar = Eigen::Isometry3d::Identity();
    T_enu_radar.linear() = from_roll_pitch_yaw(v[7], v[8], v[9]);
    T_enu_radar.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    p.T_world_body = T_enu_radar * T_radar_base;
    gt.push_back(p);
  }
  if (gt.empty()) throw InputError(path, "no poses");
  return gt;
}

std::optional<Trajectory> BoreasSource::ground_truth() const {
  const std::string path = (fs::path(root_) / "applanix" / "radar_poses.csv").string();
  if (!fs::exists(path)) return std::nullopt;
  return read_boreas_radar_poses(path, calib_.lookup("navtech", "base_link"));
}

OxfordSource::OxfordSource(const std::string& dir) : root_(dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "sequence folder does not exist");
  const fs::path radar = fs::path(dir) / "radar";
  const fs::path stamps = fs::path(dir) / "radar.timestamps";
  if (!fs::exists(stamps)) {
    scans_ = list_stamped_files(radar.string(), ".png");
    return;
  }
  TableFormat f;
  f.delimiter = ' ';
  f.columns = 2;
  const auto rows = read_numeric_table(stamps.string(), f);
  require_increasing_time(stamps.string(), rows);
  for (const auto& r : rows) {
    const auto t = static_cast<std::int64_t>(std::llround(r.values[0]));
    scans_.push_back({t, (radar / (std::to_string(t) + ".png")).string()});
  }
  if (scans_.empty()) throw InputError(stamps.string(), "no scans listed");
}

std::string OxfordSource::name() const { return folder_name(root_); }

PolarScan OxfordSource::scan(std::size_t i) const {
  const auto& [name_t_us, path] = scans_.at(i);
  PolarScan s = read_polar_png(path, oxford_layout());
  // Which azimuth names an Oxford file is not documented: accept up to one sweep either way.
  require_stamp_matches_name(s, name_t_us, path, 1.0);
  return s;
}

FrameTree OxfordSource::calibration() const {
  Eigen::Isometry3d T_base_radar = Eigen::Isometry3d::Identity();
  T_base_radar.linear() =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return FrameTree({{"base_link", "navtech", T_base_radar}});
}

Trajectory read_oxford_radar_odometry(const std::string& path,
                                      const Eigen::Isometry3d& T_base_radar) {
  TableFormat f;
  f.columns = 10;
  f.header = true;
  const auto rows = read_numeric_table(path, f);
  Trajectory gt;
  Eigen::Isometry3d T_first_radar = Eigen::Isometry3d::Identity();
  for (const auto& r : rows) {
    const auto& v = r.values;
    if (gt.empty()) gt.push_back({v[1] * 1e-6, Eigen::Isometry3d::Identity()});
    if (v[0] * 1e-6 <= gt.back().t_s)
      throw InputError(path, "source_timestamp does not increase", r.line);
    Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
    rel.linear() = from_roll_pitch_yaw(v[5], v[6], v[7]);
    rel.translation() = Eigen::Vector3d(v[2], v[3], v[4]);
    T_first_radar = T_first_radar * rel;
    gt.push_back({v[0] * 1e-6, T_base_radar * T_first_radar * T_base_radar.inverse()});
  }
  if (gt.empty()) throw InputError(path, "no poses");
  return gt;
}

std::optional<Trajectory> OxfordSource::ground_truth() const {
  const std::string path = (fs::path(root_) / "gt" / "radar_odometry.csv").string();
  if (!fs::exists(path)) return std::nullopt;
  return read_oxford_radar_odometry(path, calibration().lookup("base_link", "navtech"));
}

}  // namespace tiro::io
