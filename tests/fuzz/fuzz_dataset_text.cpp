// The text files of the Boreas and Oxford layouts. The first byte picks the reader:
// calib/T_*.txt (4x4), applanix/radar_poses.csv, gt/radar_odometry.csv; the rest is the file.
#include "fuzz_input.hpp"
#include "tiro/io/polar_datasets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto path = tiro::fuzz::scratch_file(data + 1, size - 1, ".txt");
  return tiro::fuzz::run_reader([&] {
    const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    switch (data[0] % 3) {
      case 0:
        tiro::io::read_matrix4_txt(path);
        break;
      case 1:
        tiro::io::read_boreas_radar_poses(path, T);
        break;
      default:
        tiro::io::read_oxford_radar_odometry(path, T);
        break;
    }
  });
}
