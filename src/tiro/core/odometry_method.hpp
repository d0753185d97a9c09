// The interface every odometry method implements (tiro, its ablations, the baselines), so one
// driver, one output format and one evaluation serve them all.
#pragma once

#include <cstddef>
#include <cstdint>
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

/// The IMU samples a driver feeds before `add_scan(scan)`, from index `next` of a time-ordered
/// log: every one stamped up to the sweep's last azimuth on the IMU's clock (plus
/// `imu_time_offset_us`, OdometryMethod::imu_time_offset_us), and one more, so the attitude can
/// be interpolated to the sweep's end. Returns the index one past the last of them. The CLI,
/// the Python session and the tests all feed through this, so they feed alike.
inline std::size_t imu_feed_end(const std::vector<ImuSample>& imu, std::size_t next,
                                const PolarScan& scan, std::int64_t imu_time_offset_us) {
  const std::int64_t sweep_end_us =
      (scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.back()) + imu_time_offset_us;
  while (next < imu.size() && imu[next].t_us <= sweep_end_us) ++next;
  return next < imu.size() ? next + 1 : next;
}

}  // namespace tiro
