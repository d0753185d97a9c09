#include "tiro/io/trajectory_io.hpp"

#include <cmath>
#include <cstdio>

#include "tiro/io/error.hpp"
#include "tiro/io/text_table.hpp"

namespace tiro::io {
namespace {

Eigen::Isometry3d pose_from_3x4(const std::vector<double>& v, std::size_t first,
                                const std::string& path, int line) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[first + r * 4 + c];
  if (std::abs(m.block<3, 3>(0, 0).determinant() - 1.0) > 1e-2)
    throw InputError(path, "rotation part is not a rotation (det far from 1)", line);
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

std::string format_line(const StampedPose& p, TrajectoryFormat f) {
  char buf[512];
  const Eigen::Isometry3d& T = p.T_world_body;
  if (f == TrajectoryFormat::kTum) {
    Eigen::Quaterniond q(T.rotation());
    q.normalize();
    const auto& t = T.translation();
    std::snprintf(buf, sizeof buf, "%.9f %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", p.t_s, t.x(),
                  t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    return buf;
  }
  const Eigen::Matrix4d m = (f == TrajectoryFormat::kBoreas ? T.inverse() : T).matrix();
  int n = 0;
  if (f == TrajectoryFormat::kBoreas)
    n += std::snprintf(buf, sizeof buf, "%lld ", static_cast<long long>(std::llround(p.t_s * 1e6)));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      n += std::snprintf(buf + n, sizeof buf - n, (r == 2 && c == 3) ? "%.9e\n" : "%.9e ", m(r, c));
  return buf;
}

}  // namespace

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "boreas") return TrajectoryFormat::kBoreas;
  throw ConfigError("unknown trajectory format '" + name + "' (expected tum, kitti or boreas)");
}

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format) {
  TableFormat tf;
  tf.delimiter = ' ';
  tf.columns = format == TrajectoryFormat::kTum ? 8 : format == TrajectoryFormat::kKitti ? 12 : 13;
  const auto rows = read_numeric_table(path, tf);
  if (rows.empty()) throw InputError(path, "trajectory file has no poses");
  if (format != TrajectoryFormat::kKitti) require_increasing_time(path, rows);
  Trajectory traj;
  traj.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& v = rows[i].values;
    StampedPose p;
    if (format == TrajectoryFormat::kTum) {
      p.t_s = v[0];
      Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (q.norm() < 1e-6) throw InputError(path, "quaternion has zero norm", rows[i].line);
      p.T_world_body = Eigen::Translation3d(v[1], v[2], v[3]) * q.normalized();
    } else if (format == TrajectoryFormat::kKitti) {
      p.t_s = static_cast<double>(i);
      p.T_world_body = pose_from_3x4(v, 0, path, rows[i].line);
    } else {
      p.t_s = v[0] * 1e-6;
      p.T_world_body = pose_from_3x4(v, 1, path, rows[i].line).inverse();
    }
    traj.push_back(p);
  }
  return traj;
}

void write_trajectory(const std::string& path, const Trajectory& traj, TrajectoryFormat format) {
  TrajectoryWriter w(path, format);
  for (const auto& p : traj) w.write(p);
}

struct TrajectoryWriter::Impl {
  std::FILE* file = nullptr;
  TrajectoryFormat format;
  std::string path;
};

TrajectoryWriter::TrajectoryWriter(const std::string& path, TrajectoryFormat format)
    : impl_(std::make_unique<Impl>(Impl{std::fopen(path.c_str(), "w"), format, path})) {
  if (!impl_->file) throw InputError(path, "cannot open for writing");
}
TrajectoryWriter::~TrajectoryWriter() {
  if (impl_->file) std::fclose(impl_->file);
}
void TrajectoryWriter::write(const StampedPose& pose) {
  const std::string line = format_line(pose, impl_->format);
  if (std::fputs(line.c_str(), impl_->file) < 0) throw InputError(impl_->path, "write failed");
  std::fflush(impl_->file);
}

}  // namespace tiro::io
