// Little-endian CDR (XCDR1, as ROS 2 writes it): every primitive is aligned to its own size,
// counted from the byte after the 4-byte encapsulation header 00 01 00 00.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "tiro/io/error.hpp"

namespace tiro::io {

class CdrReader {
 public:
  /// Checks the encapsulation header; throws InputError naming `name` when it is not CDR_LE.
  CdrReader(const std::uint8_t* data, std::size_t size, const std::string& name)
      : data_(data), size_(size), name_(name) {
    if (size < 4 || data[0] != 0x00 || data[1] != 0x01)
      throw InputError(name, "not a little-endian CDR payload (expected header 00 01)");
  }
  template <typename T>
  T read(const char* what) {
    align(sizeof(T));
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string read_string(const char* what) {
    const auto len = read<std::uint32_t>(what);
    need(len, what);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), len);
    pos_ += len;
    if (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  template <typename T>
  std::vector<T> read_sequence(const char* what) {
    const auto n = read<std::uint32_t>(what);
    align(sizeof(T));
    // Alignment may already have stepped past the end: check that before the subtraction.
    if (pos_ > size_ || n > (size_ - pos_) / sizeof(T))
      throw InputError(name_, std::string("truncated CDR message while reading ") + what);
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), data_ + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  void read_doubles(double* out, int n, const char* what) {
    for (int i = 0; i < n; ++i) out[i] = read<double>(what);
  }

 private:
  static constexpr std::size_t kOrigin = 4;
  void align(std::size_t a) { pos_ = kOrigin + ((pos_ - kOrigin + a - 1) / a) * a; }
  void need(std::size_t n, const char* what) const {
    if (pos_ > size_ || size_ - pos_ < n)
      throw InputError(name_, std::string("truncated CDR message while reading ") + what);
  }
  const std::uint8_t* data_;
  std::size_t size_;
  const std::string& name_;
  std::size_t pos_ = kOrigin;
};

class CdrWriter {
 public:
  CdrWriter() : buf_{0x00, 0x01, 0x00, 0x00} {}
  template <typename T>
  void write(T v) {
    align(sizeof(T));
    const auto at = buf_.size();
    buf_.resize(at + sizeof(T));
    std::memcpy(buf_.data() + at, &v, sizeof(T));
  }
  void write_string(const std::string& s) {
    write<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    buf_.insert(buf_.end(), s.begin(), s.end());
    buf_.push_back(0);
  }
  template <typename T>
  void write_sequence(const T* v, std::size_t n) {
    write<std::uint32_t>(static_cast<std::uint32_t>(n));
    align(sizeof(T));
    const auto at = buf_.size();
    buf_.resize(at + n * sizeof(T));
    if (n) std::memcpy(buf_.data() + at, v, n * sizeof(T));
  }
  std::vector<std::uint8_t> take() { return std::move(buf_); }

 private:
  void align(std::size_t a) {
    while ((buf_.size() - 4) % a != 0) buf_.push_back(0);
  }
  std::vector<std::uint8_t> buf_;
};

}  // namespace tiro::io
