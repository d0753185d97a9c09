#include "tiro/core/voxel_grid.hpp"

#include <cmath>

namespace tiro {

std::int64_t VoxelGrid2D::key(const Eigen::Vector2d& p) const {
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() / voxel_m_));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() / voxel_m_));
  return (ix << 32) ^ (iy & 0xFFFFFFFFLL);
}

void VoxelGrid2D::add(const Eigen::Vector2d& p, double w) {
  const auto [it, inserted] = index_.try_emplace(key(p), cells_.size());
  if (inserted) cells_.emplace_back();
  Cell& c = cells_[it->second];
  c.sum += p;
  c.weight_sum += w;
  ++c.count;
}

std::vector<Eigen::Vector2d> VoxelGrid2D::centroids() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(cells_.size());
  for (const auto& c : cells_) out.push_back(c.sum / c.count);
  return out;
}

std::vector<double> VoxelGrid2D::mean_weights() const {
  std::vector<double> out;
  out.reserve(cells_.size());
  for (const auto& c : cells_) out.push_back(c.weight_sum / c.count);
  return out;
}

}  // namespace tiro
