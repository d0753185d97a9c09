// Sensor folders whose file names are microsecond stamps (FoMo navtech/, Boreas and Oxford
// radar/): listing, sorting and the checks every such reader needs.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tiro::io {

/// (stamp in us, path) of every `*<extension>` file in `dir`, sorted by stamp. Throws InputError if
/// the folder is missing, holds no such file, a name is not a non-negative integer, or two files
/// share a stamp.
std::vector<std::pair<std::int64_t, std::string>> list_stamped_files(const std::string& dir,
                                                                     const std::string& extension);

}  // namespace tiro::io
