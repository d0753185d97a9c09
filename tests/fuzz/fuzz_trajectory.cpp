// Trajectory files. The first byte picks the format (TUM, KITTI, Boreas), the rest is the file.
#include "fuzz_input.hpp"
#include "tiro/io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using tiro::io::TrajectoryFormat;
  const TrajectoryFormat formats[] = {TrajectoryFormat::kTum, TrajectoryFormat::kKitti,
                                      TrajectoryFormat::kBoreas};
  const auto format = formats[data[0] % 3];
  const auto path = tiro::fuzz::scratch_file(data + 1, size - 1, ".txt");
  return tiro::fuzz::run_reader([&] { tiro::io::read_trajectory(path, format); });
}
