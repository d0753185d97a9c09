#include "tiro/io/stamped_files.hpp"

#include <algorithm>
#include <charconv>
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

}  // namespace tiro::io
