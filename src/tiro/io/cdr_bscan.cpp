#include "tiro/io/cdr_bscan.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "tiro/io/cdr.hpp"
#include "tiro/io/error.hpp"

namespace tiro::io {

BScanMessage decode_bscan_cdr(const std::vector<std::uint8_t>& payload, const std::string& name,
                              const PolarLayout& layout) {
  CdrReader c(payload.data(), payload.size(), name);
  BScanMessage m;
  m.stamp_sec = c.read<std::int32_t>("header.stamp.sec");
  m.stamp_nanosec = c.read<std::uint32_t>("header.stamp.nanosec");
  m.frame_id = c.read_string("header.frame_id");
  const auto height = c.read<std::uint32_t>("height");
  const auto width = c.read<std::uint32_t>("width");
  m.encoding = c.read_string("encoding");
  c.read<std::uint8_t>("is_bigendian");
  const auto step = c.read<std::uint32_t>("step");
  auto data = c.read_sequence<std::uint8_t>("data");
  auto encoders = c.read_sequence<std::uint16_t>("encoder_values");
  m.timestamps_ns = c.read_sequence<std::uint64_t>("timestamps");

  if (m.encoding != "8UC1" && m.encoding != "mono8")
    throw InputError(name, "unsupported image encoding '" + m.encoding + "'");
  if (step != width || data.size() != static_cast<std::size_t>(height) * width)
    throw InputError(name, "image data size " + std::to_string(data.size()) + " does not match " +
                               std::to_string(height) + " x " + std::to_string(width));
  if (encoders.size() != height || m.timestamps_ns.size() != height)
    throw InputError(name, "encoder_values (" + std::to_string(encoders.size()) +
                               ") and timestamps (" + std::to_string(m.timestamps_ns.size()) +
                               ") must both have one entry per image row (" +
                               std::to_string(height) + ")");
  PolarScan& s = m.scan;
  s.num_bins = static_cast<int>(width);
  s.range_resolution_m = layout.range_resolution_m;
  s.range_offset_m = layout.range_offset_m;
  s.encoder_per_rev = layout.encoder_per_rev;
  s.intensity = std::move(data);
  s.encoder = std::move(encoders);
  s.row_flag.assign(height, 0);
  s.azimuth_t_us.resize(height);
  for (std::size_t a = 0; a < height; ++a)
    s.azimuth_t_us[a] = static_cast<std::int64_t>(m.timestamps_ns[a] / 1000);
  if (const std::string problem = azimuth_rows_problem(s); !problem.empty())
    throw InputError(name, problem);
  set_azimuths_from_encoder(s);
  if (height == 0) throw InputError(name, "message has no azimuths");
  s.t_us = s.azimuth_t_us[0];
  return m;
}

}  // namespace tiro::io
