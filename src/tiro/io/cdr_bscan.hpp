// Decoder for one ROS 2 `navtech_msgs/msg/RadarBScanMsg` serialised as CDR (little-endian,
// 4-byte encapsulation header 00 01 00 00). Kept free of any bag logic so an MCAP reader can
// hand it message payloads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/io/polar_png.hpp"

namespace tiro::io {

struct BScanMessage {
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  std::string frame_id;
  std::string encoding;
  std::vector<std::uint64_t> timestamps_ns;  ///< per azimuth, NANOseconds as on the wire
  PolarScan scan;                            ///< timestamps converted to microseconds
};

/// Throws InputError (naming `name`) on a short buffer, wrong encapsulation, an encoding other
/// than 8UC1/mono8, or per-azimuth arrays whose length differs from the image height.
BScanMessage decode_bscan_cdr(const std::vector<std::uint8_t>& payload, const std::string& name,
                              const PolarLayout& layout = fomo_layout());

}  // namespace tiro::io
