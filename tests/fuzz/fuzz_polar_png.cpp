// PNG decode and the FoMo polar layout (row header: 8-byte stamp, 2-byte encoder, valid flag).
#include <vector>

#include "fuzz_input.hpp"
#include "tiro/io/png.hpp"
#include "tiro/io/polar_png.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  return tiro::fuzz::run_reader([&] {
    auto image = tiro::io::decode_png_gray8(bytes, "fuzz.png");
    // Any width, so small inputs reach the row parser; FoMo's width check is tested elsewhere.
    auto layout = tiro::io::fomo_layout();
    layout.expected_bins = 0;
    tiro::io::polar_scan_from_image(std::move(image), layout, "fuzz.png");
  });
}
