// calib/transforms.json: the frame tree with translations and quaternions.
#include "fuzz_input.hpp"
#include "tiro/io/frame_tree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = tiro::fuzz::scratch_file(data, size, ".json");
  return tiro::fuzz::run_reader([&] { tiro::io::read_transforms_json(path); });
}
