// A ROS 2 bag as one MCAP file: container records, chunk decompression (zstd, lz4), the summary
// and the linear scan, then the CDR messages in it (RadarBScanMsg, Imu, TFMessage) and the tree.
#include "fuzz_input.hpp"
#include "tiro/io/rosbag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = tiro::fuzz::scratch_file(data, size, ".mcap");
  return tiro::fuzz::run_reader([&] {
    const tiro::io::RosbagSource bag(path);
    for (std::size_t i = 0; i < bag.num_scans(); ++i) bag.scan(i);
    bag.calibration();
  });
}
