#include "tiro/io/cdr_bscan.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "tiro/io/error.hpp"

namespace tiro::io {
namespace {

// CDR aligns each primitive to its size, relative to the byte after the encapsulation header.
class CdrCursor {
 public:
  CdrCursor(const std::vector<std::uint8_t>& buf, const std::string& name)
      : buf_(buf), name_(name) {}
  template <typename T>
  T read(const char* what) {
    align(sizeof(T));
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, &buf_[pos_], sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string read_string(const char* what) {
    const auto len = read<std::uint32_t>(what);
    need(len, what);
    std::string s(reinterpret_cast<const char*>(&buf_[pos_]), len);
    pos_ += len;
    if (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  template <typename T>
  std::vector<T> read_sequence(const char* what) {
    const auto n = read<std::uint32_t>(what);
    align(sizeof(T));
    need(static_cast<std::size_t>(n) * sizeof(T), what);
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), &buf_[pos_], n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }

 private:
  static constexpr std::size_t kOrigin = 4;
  void align(std::size_t a) { pos_ = kOrigin + ((pos_ - kOrigin + a - 1) / a) * a; }
  void need(std::size_t n, const char* what) const {
    if (pos_ > buf_.size() || buf_.size() - pos_ < n)
      throw InputError(name_, std::string("truncated CDR message while reading ") + what);
  }
  const std::vector<std::uint8_t>& buf_;
  const std::string& name_;
  std::size_t pos_ = kOrigin;
};

}  // namespace

BScanMessage decode_bscan_cdr(const std::vector<std::uint8_t>& payload, const std::string& name,
                              const PolarLayout& layout) {
  if (payload.size() < 4 || payload[0] != 0x00 || payload[1] != 0x01)
    throw InputError(name, "not a little-endian CDR payload (expected header 00 01)");
  CdrCursor c(payload, name);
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
  s.azimuth_rad.resize(height);
  for (std::size_t a = 0; a < height; ++a) {
    s.azimuth_t_us[a] = static_cast<std::int64_t>(m.timestamps_ns[a] / 1000);
    if (a > 0 && m.timestamps_ns[a] <= m.timestamps_ns[a - 1])
      throw InputError(name, "azimuth " + std::to_string(a) +
                                 ": timestamp not after the previous one (unsorted or duplicate)");
    if (s.encoder[a] >= layout.encoder_per_rev)
      throw InputError(name, "azimuth " + std::to_string(a) + ": encoder count out of range");
    s.azimuth_rad[a] = s.encoder[a] * (2.0 * std::numbers::pi / layout.encoder_per_rev);
  }
  if (height == 0) throw InputError(name, "message has no azimuths");
  s.t_us = s.azimuth_t_us[0];
  return m;
}

}  // namespace tiro::io
