// What the pipeline consumes: scans in time order, the IMU log, extrinsics and (optionally)
// ground truth. Implemented by the dataset readers (FoMo, Boreas, Oxford, ROS 2 bags) and by the
// simulator (in memory).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/io/frame_tree.hpp"

namespace tiro::io {

class SequenceSource {
 public:
  virtual ~SequenceSource() = default;
  virtual std::string name() const = 0;
  virtual std::size_t num_scans() const = 0;
  virtual PolarScan scan(std::size_t i) const = 0;
  virtual std::vector<ImuSample> imu() const = 0;
  /// false for radar-only datasets: the run falls back to a method that needs no IMU.
  virtual bool has_imu() const { return true; }
  virtual FrameTree calibration() const = 0;
  /// Ground truth for scoring: 6-DoF when available, else positions only.
  virtual std::optional<Trajectory> ground_truth() const = 0;
};

}  // namespace tiro::io
