// The odometry configuration YAML (`tiro run --config`): keys, types, ranges.
#include "fuzz_input.hpp"
#include "tiro/io/odometry_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = tiro::fuzz::scratch_file(data, size, ".yaml");
  return tiro::fuzz::run_reader([&] {
    tiro::OdometryConfig cfg;
    tiro::io::load_odometry_config(path, cfg);
    tiro::io::validate(cfg);
  });
}
