// The interface every odometry method implements (tiro, its ablations, the baselines), so one
// driver, one output format and one evaluation serve them all.
#pragma once

#include <string>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro {

struct ScanResult;

class OdometryMethod {
 public:
  virtual ~OdometryMethod() = default;
  virtual void add_imu(const ImuSample& sample) = 0;
  virtual ScanResult add_scan(const PolarScan& scan) = 0;
  /// How much later the IMU's stamps run than the radar's, us: a driver feeds the IMU up to a
  /// sweep's end plus this. 0 for the methods that read no IMU.
  virtual std::int64_t imu_time_offset_us() const { return 0; }
  virtual const std::vector<std::string>& warnings() const = 0;
};

}  // namespace tiro
