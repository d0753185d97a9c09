// CDR payloads of the ROS 2 messages a bag carries besides the radar: the first byte picks
// sensor_msgs/msg/Imu (even) or tf2_msgs/msg/TFMessage (odd), the rest is the payload.
#include "fuzz_input.hpp"
#include "tiro/io/ros2_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  return tiro::fuzz::run_reader([&] {
    if (data[0] % 2 == 0)
      tiro::io::decode_imu_cdr(data + 1, size - 1, "fuzz imu");
    else
      tiro::io::decode_tf_message_cdr(data + 1, size - 1, "fuzz tf");
  });
}
