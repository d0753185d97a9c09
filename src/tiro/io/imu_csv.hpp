// FoMo IMU CSV (vectornav.csv, xsens.csv). Header `t,ax,ay,az,lx,ly,lz`; parsed BY POSITION:
//   t        microseconds
//   ax ay az ANGULAR rate in rad/s (the "a" is not acceleration)
//   lx ly lz LINEAR acceleration, specific force in m/s^2 (+9.7 on z at rest)
// in the sensor's own frame (`vectornav` / `xsens` in calib/transforms.json).
#pragma once

#include <string>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro::io {

/// Throws InputError naming the file and line on a wrong column count, a non-number, NaN,
/// or a timestamp that is not strictly after the previous one.
std::vector<ImuSample> read_imu_csv(const std::string& path);
void write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples);

}  // namespace tiro::io
