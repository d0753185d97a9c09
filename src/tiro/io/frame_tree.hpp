// calib/transforms.json: a list of {"from","to","position","orientation"}, each the pose of
// frame `to` in frame `from` (ROS TF parent -> child). FrameTree answers T_a_b for any two
// connected frames by walking the tree.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace tiro::io {

struct FrameTransform {
  std::string from, to;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
};

class FrameTree {
 public:
  FrameTree() = default;
  explicit FrameTree(std::vector<FrameTransform> edges);
  /// Pose of frame `child` expressed in frame `parent` (maps child coordinates to parent).
  /// Throws std::out_of_range naming the frames if they are unknown or not connected.
  Eigen::Isometry3d lookup(const std::string& parent, const std::string& child) const;
  bool has_frame(const std::string& frame) const { return adjacency_.count(frame) != 0; }
  const std::vector<FrameTransform>& edges() const { return edges_; }

 private:
  std::vector<FrameTransform> edges_;
  std::map<std::string, std::vector<std::pair<std::string, Eigen::Isometry3d>>> adjacency_;
};

FrameTree read_transforms_json(const std::string& path);
/// The tree as write_transforms_json + read_transforms_json return it (rotations through a unit
/// quaternion), so an in-memory source hands out exactly what its files would.
FrameTree as_stored(const FrameTree& tree);
void write_transforms_json(const std::string& path, const FrameTree& tree);

}  // namespace tiro::io
