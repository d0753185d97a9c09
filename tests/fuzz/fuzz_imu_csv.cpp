// vectornav.csv / xsens.csv: header, then t_ns and nine numbers per row.
#include "fuzz_input.hpp"
#include "tiro/io/imu_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = tiro::fuzz::scratch_file(data, size, ".csv");
  return tiro::fuzz::run_reader([&] { tiro::io::read_imu_csv(path); });
}
