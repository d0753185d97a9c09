// navtech_msgs/msg/RadarBScanMsg as CDR, the payload of a ROS 2 bag message.
#include <vector>

#include "fuzz_input.hpp"
#include "tiro/io/cdr_bscan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  return tiro::fuzz::run_reader([&] {
    auto layout = tiro::io::fomo_layout();
    layout.expected_bins = 0;
    tiro::io::decode_bscan_cdr(bytes, "fuzz.cdr", layout);
  });
}
