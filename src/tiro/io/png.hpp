// 8-bit grayscale PNG decode/encode. Inflate/deflate and CRC come from libdeflate; the PNG
// container and the row unfilter are the small part written here, because libpng's generic
// path costs ~20 ms per 400 x 6859 radar scan and this one ~7 ms (see bench/).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tiro::io {

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< height x width, row-major
};

/// Decodes an 8-bit grayscale, non-interlaced PNG. `name` is used in error messages.
/// Throws InputError on a bad signature, truncated or corrupt chunk (CRC), unsupported pixel
/// format, or a zlib stream that does not inflate to exactly height * (width + 1) bytes.
GrayImage decode_png_gray8(const std::vector<std::uint8_t>& file_bytes, const std::string& name);

/// Encodes with the "Sub" filter on every row (what FoMo's files use). level: 1 (fast) .. 12.
std::vector<std::uint8_t> encode_png_gray8(const GrayImage& image, int compression_level = 3);

std::vector<std::uint8_t> read_file_bytes(const std::string& path);
void write_file_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes);

}  // namespace tiro::io
