// 2-D voxel (pixel) grid with per-cell centroids: subsampling of scans and the storage of submaps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace tiro {

class VoxelGrid2D {
 public:
  explicit VoxelGrid2D(double voxel_m = 1.0) : voxel_m_(voxel_m) {}
  void add(const Eigen::Vector2d& p, double weight = 1.0);
  std::size_t size() const { return cells_.size(); }
  /// Centroids in insertion order of their cells (deterministic).
  std::vector<Eigen::Vector2d> centroids() const;
  /// Mean weight of the points in each cell, same order as centroids().
  std::vector<double> mean_weights() const;
  double voxel_m() const { return voxel_m_; }

 private:
  struct Cell {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weight_sum = 0;
    int count = 0;
  };
  std::int64_t key(const Eigen::Vector2d& p) const;
  double voxel_m_;
  std::unordered_map<std::int64_t, std::size_t> index_;
  std::vector<Cell> cells_;
};

}  // namespace tiro
