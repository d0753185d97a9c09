// A one-line progress bar on stderr (only when stderr is a terminal, so logs stay clean).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace tiro::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, bool enabled = true)
      : label_(std::move(label)),
        total_(total),
        enabled_(enabled && isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}
  void update(std::size_t done, const std::string& extra = "") {
    if (!enabled_ || total_ == 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double frac = double(done) / double(total_);
    const int width = 30, filled = int(frac * width);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? elapsed * (total_ - done) / done : 0;
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %s  ETA %.0fs   ", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done,
                 total_, extra.c_str(), eta);
    if (done >= total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_{};
};

}  // namespace tiro::cli
