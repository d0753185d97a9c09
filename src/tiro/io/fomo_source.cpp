#include "tiro/io/fomo_source.hpp"

#include <filesystem>

#include "tiro/io/trajectory_io.hpp"

namespace tiro::io {

std::string FomoSource::name() const {
  return std::filesystem::path(reader_.root()).lexically_normal().filename().string();
}

std::optional<Trajectory> FomoSource::ground_truth() const {
  const auto six = std::filesystem::path(reader_.root()) / "gt_6dof.txt";
  if (std::filesystem::exists(six)) return read_trajectory(six.string(), TrajectoryFormat::kTum);
  if (reader_.has_ground_truth()) return reader_.read_ground_truth();
  return std::nullopt;
}

}  // namespace tiro::io
