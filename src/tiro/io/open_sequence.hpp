// One entry point for every recorded input `tiro run` accepts: finds the layout of a path and
// opens it as a SequenceSource.
#pragma once

#include <memory>
#include <string>

#include "tiro/io/sequence_source.hpp"

namespace tiro::io {

enum class SequenceFormat { kAuto, kFomo, kBoreas, kOxford, kRosbag };

/// "auto" | "fomo" | "boreas" | "oxford" | "rosbag"; throws ConfigError for anything else.
SequenceFormat parse_sequence_format(const std::string& name);
std::string to_string(SequenceFormat format);

/// The layout of `path`, from what it contains:
///   a `.mcap` or `.db3` file, or a folder with metadata.yaml -> rosbag
///   navtech/                                  -> fomo
///   radar/ with calib/ or applanix/           -> boreas
///   radar/ with radar.timestamps or gt/       -> oxford
/// Throws InputError naming the path and what was looked for when none matches.
SequenceFormat detect_sequence_format(const std::string& path);

/// ROS 2 bag topics; empty tries FoMo's names (see rosbag.hpp).
struct BagTopics {
  std::string radar;  ///< navtech_msgs/msg/RadarBScanMsg
  std::string imu;    ///< sensor_msgs/msg/Imu
};

/// Opens `path` in `format` (kAuto detects it). Topics and calib_path (a transforms.json used
/// instead of the bag's /tf_static) apply to ROS 2 bags only.
std::unique_ptr<SequenceSource> open_sequence(const std::string& path,
                                              SequenceFormat format = SequenceFormat::kAuto,
                                              const BagTopics& topics = {},
                                              const std::string& calib_path = "");

}  // namespace tiro::io
