#include "tiro/core/kstrongest.hpp"

#include <algorithm>
#include <cmath>

namespace tiro {

namespace {

// Bins are tested in blocks: a block whose brightest bin cannot enter the current top k is
// skipped with one max-reduction, which the compiler vectorises. In a radar row most bins are
// noise well below the k-th strongest return, so most blocks are skipped.
constexpr int kBlockBins = 32;

std::uint8_t block_max(const std::uint8_t* p, int n) {
  std::uint8_t m = 0;
  for (int i = 0; i < n; ++i) m = std::max(m, p[i]);
  return m;
}

// The k best candidates of one row, best first. A candidate is packed as
// (intensity << 16 | (0xFFFF - bin)): one integer comparison orders by intensity, then nearer
// bin first, so the result is unique (deterministic on ties) and equals a full sort's top k.
class TopK {
 public:
  explicit TopK(int k) : k_(k) {}
  void clear() { n_ = 0; }
  int size() const { return n_; }
  std::uint32_t operator[](int i) const { return keys_[i]; }
  /// A block can be skipped when its brightest bin does not beat the entry to be evicted.
  /// Later bins lose ties (larger bin), so an equal intensity cannot enter a full list.
  int entry_threshold(int tau_raw) const { return n_ < k_ ? tau_raw : int(keys_[n_ - 1] >> 16); }
  void offer(std::uint32_t key) {
    if (n_ == k_ && key <= keys_[n_ - 1]) return;
    int i = n_ < k_ ? n_++ : n_ - 1;
    for (; i > 0 && keys_[i - 1] < key; --i) keys_[i] = keys_[i - 1];
    keys_[i] = key;
  }

 private:
  int k_;
  int n_ = 0;
  std::uint32_t keys_[kMaxK];
};

}  // namespace

std::vector<RadarPoint> extract_k_strongest(const PolarScan& scan, const KStrongestConfig& cfg) {
  std::vector<RadarPoint> out;
  if (scan.num_bins <= 0 || cfg.k <= 0) return out;
  const int k = std::min(cfg.k, kMaxK);
  const double res = scan.range_resolution_m, off = scan.range_offset_m;
  const int first = std::max(0, static_cast<int>(std::ceil((cfg.r_min_m - off) / res)));
  const int last =
      std::min(scan.num_bins - 1, static_cast<int>(std::floor((cfg.r_max_m - off) / res)));
  out.reserve(scan.num_azimuths() * k);
  TopK top(k);
  for (std::size_t a = 0; a < scan.num_azimuths(); ++a) {
    const std::uint8_t* row = scan.row(a);
    top.clear();
    for (int b0 = first; b0 <= last; b0 += kBlockBins) {
      const int n = std::min(kBlockBins, last - b0 + 1);
      if (block_max(row + b0, n) <= top.entry_threshold(cfg.tau_raw)) continue;
      for (int b = b0; b < b0 + n; ++b) {
        const int v = row[b];
        if (v <= cfg.tau_raw) continue;
        if (cfg.peaks_only &&
            ((b > 0 && row[b - 1] > v) || (b + 1 < scan.num_bins && row[b + 1] >= v)))
          continue;
        top.offer((std::uint32_t(v) << 16) | (0xFFFFu - std::uint32_t(b)));
      }
    }
    const double c = std::cos(scan.azimuth_rad[a]), s = std::sin(scan.azimuth_rad[a]);
    for (int i = 0; i < top.size(); ++i) {
      const int b = 0xFFFF - static_cast<int>(top[i] & 0xFFFFu);
      const double r = b * res + off;
      out.push_back(
          {Eigen::Vector3d(r * c, r * s, 0.0), scan.azimuth_t_us[a], float(top[i] >> 16)});
    }
  }
  return out;
}

}  // namespace tiro
