// The ROS 2 messages tiro reads from and writes to bags, as CDR payloads:
//   sensor_msgs/msg/Imu, tf2_msgs/msg/TFMessage (/tf_static), navtech_msgs/msg/RadarBScanMsg
//   (decoded in cdr_bscan.hpp). The .msg texts are what a bag's schema records carry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiro/core/types.hpp"
#include "tiro/io/frame_tree.hpp"

namespace tiro::io {

extern const char* const kImuMsgName;    ///< "sensor_msgs/msg/Imu"
extern const char* const kTfMsgName;     ///< "tf2_msgs/msg/TFMessage"
extern const char* const kBScanMsgName;  ///< "navtech_msgs/msg/RadarBScanMsg"
/// ros2msg schema texts (with their dependencies) for the three messages.
std::string imu_msg_definition();
std::string tf_msg_definition();
std::string bscan_msg_definition();

struct ImuMessage {
  ImuSample sample;  ///< t_us from header.stamp
  std::string frame_id;
};
/// Throws InputError naming `name` on a truncated payload or a non-finite rate or acceleration.
ImuMessage decode_imu_cdr(const std::uint8_t* data, std::size_t size, const std::string& name);
std::vector<std::uint8_t> encode_imu_cdr(const ImuSample& sample, const std::string& frame_id);

/// Each TransformStamped as a FrameTransform from header.frame_id to child_frame_id. Throws on a
/// truncated payload, non-finite values or a quaternion whose norm is not 1 (within 1e-3).
std::vector<FrameTransform> decode_tf_message_cdr(const std::uint8_t* data, std::size_t size,
                                                  const std::string& name);
std::vector<std::uint8_t> encode_tf_message_cdr(const std::vector<FrameTransform>& transforms,
                                                std::int64_t stamp_us);

/// A RadarBScanMsg for one scan: image rows = azimuths, header stamp = the first azimuth.
std::vector<std::uint8_t> encode_bscan_cdr(const PolarScan& scan, const std::string& frame_id);

}  // namespace tiro::io
