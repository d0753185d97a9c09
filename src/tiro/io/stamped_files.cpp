#include "tiro/io/stamped_files.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>

#include "tiro/io/error.hpp"

namespace fs = std::filesystem;

namespace tiro::io {

std::vector<std::pair<std::int64_t, std::string>> list_stamped_files(const std::string& dir,
                                                                     const std::string& extension) {
  if (!fs::is_directory(dir)) throw InputError(dir, "missing folder");
  std::vector<std::pair<std::int64_t, std::string>> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != extension) continue;
    const std::string stem = entry.path().stem().string();
    std::int64_t t = 0;
    const auto [ptr, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), t);
    if (ec != std::errc() || ptr != stem.data() + stem.size() || t < 0)
      throw InputError(entry.path().string(), "file name is not a microsecond timestamp");
    files.push_back({t, entry.path().string()});
  }
  if (files.empty()) throw InputError(dir, "no " + extension + " files");
  std::sort(files.begin(), files.end());
  for (std::size_t i = 1; i < files.size(); ++i)
    if (files[i].first == files[i - 1].first)
      throw InputError(files[i].second,
                       "duplicate scan timestamp (also " + files[i - 1].second + ")");
  return files;
}

void require_stamp_matches_name(const PolarScan& scan, std::int64_t name_t_us,
                                const std::string& path, double tolerance_sweeps) {
  const std::int64_t sweep_us = scan.azimuth_t_us.back() - scan.azimuth_t_us.front();
  const auto tolerance_us =
      std::max<std::int64_t>(1000, static_cast<std::int64_t>(tolerance_sweeps * sweep_us));
  if (std::abs(scan.t_us - name_t_us) > tolerance_us)
    throw InputError(path, "embedded azimuth stamp " + std::to_string(scan.t_us) +
                               " us does not match the file name (" + std::to_string(name_t_us) +
                               " us): off by " + std::to_string((scan.t_us - name_t_us) / 1000) +
                               " ms");
}

}  // namespace tiro::io
