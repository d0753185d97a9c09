// ROS 2 bags as a SequenceSource, and a writer that turns any source into an MCAP bag.
//
// Accepted: one `.mcap` file, one `.db3` file (rosbag2's SQLite storage), or a rosbag2 folder
// (metadata.yaml listing its files; without it, every .mcap/.db3 in the folder, sorted).
// Read from it:
//   - radar: navtech_msgs/msg/RadarBScanMsg on topics.radar, in recording order;
//   - IMU: sensor_msgs/msg/Imu on topics.imu, stamped by header.stamp (none: radar-only);
//   - extrinsics: /tf_static (every TFMessage on it), or calib_path (a transforms.json) instead.
//     When the tree names the radar or IMU by its message frame_id rather than FoMo's navtech /
//     vectornav, that frame is joined to FoMo's name by an identity edge.
//   - ground truth, for scoring only: gt_6dof.txt or gt.txt (TUM) inside a bag folder, or
//     <bag>.gt_6dof.txt / <bag>.gt.txt beside a single bag file (what `tiro sim --out X.mcap`
//     writes).
// An empty topic name tries FoMo's names in order: /radar/b_scan_msg, /navtech/b_scan_msg for
// the radar; /vn100/data_raw, /vectornav/data_raw, /imu/data for the IMU.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tiro/io/mcap.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/io/sequence_source.hpp"

namespace tiro::io {

class RosbagSource : public SequenceSource {
 public:
  /// Reads the bag's topics, the IMU and /tf_static; scans are decoded on demand. Throws
  /// InputError naming the file for a missing, truncated or corrupt bag, a missing radar topic
  /// (the message lists the topics there are) or a topic of the wrong type.
  RosbagSource(const std::string& path, const BagTopics& topics = {},
               const std::string& calib_path = "");
  ~RosbagSource() override;
  std::string name() const override;
  std::size_t num_scans() const override { return scans_.size(); }
  PolarScan scan(std::size_t i) const override;
  std::vector<ImuSample> imu() const override { return imu_; }
  bool has_imu() const override { return !imu_.empty(); }
  FrameTree calibration() const override;
  std::optional<Trajectory> ground_truth() const override;
  const std::string& radar_topic() const { return radar_topic_; }
  const std::string& imu_topic() const { return imu_topic_; }

  class File;  ///< one storage file (MCAP or SQLite)

 private:
  struct ScanRef {
    std::size_t file = 0;
    McapReader::MessageRef mcap;  ///< MCAP: where the message is
    std::int64_t row_id = 0;      ///< SQLite: messages.id
  };
  std::string path_;
  std::vector<std::unique_ptr<File>> files_;
  std::vector<ScanRef> scans_;
  std::vector<ImuSample> imu_;
  std::vector<FrameTransform> tf_static_;
  std::string calib_path_, radar_topic_, imu_topic_, radar_frame_, imu_frame_, gt_path_;
};

/// Writes `src` as an MCAP bag: /tf_static once, the IMU on /vn100/data_raw and the radar on
/// /radar/b_scan_msg (FoMo's recorded topics), interleaved by time (a scan is logged at its last
/// azimuth). Ground truth, if any, goes beside it as <path>.gt_6dof.txt.
void write_mcap_session(const SequenceSource& src, const std::string& path,
                        McapWriter::Compression compression = McapWriter::Compression::kZstd,
                        const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace tiro::io
