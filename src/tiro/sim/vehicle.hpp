// Skid-steer vehicle (Clearpath Warthog-like) driven along the scenario path: speed profile,
// attitude from the terrain under its four wheels, lateral slip from yaw rate and cross slope.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tiro/sim/scenario.hpp"

namespace tiro::sim {

/// Smooth 6-DoF ground truth of base_link sampled at a fixed rate.
struct GroundTruth {
  double rate_hz = 200;
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Quaterniond> orientation;
  std::vector<double> speed_m_s;
  double duration_s() const { return t_s.empty() ? 0 : t_s.back(); }
  /// Linear position, slerped orientation; clamped to the ends.
  Eigen::Isometry3d at(double t_s) const;
};

GroundTruth simulate_vehicle(const ScenarioConfig& cfg, const Path& path, const World& world,
                             double rate_hz = 200);

}  // namespace tiro::sim
