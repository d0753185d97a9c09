// Sensor folders whose file names are microsecond stamps (FoMo navtech/, Boreas and Oxford
// radar/): listing, sorting and the checks every such reader needs.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro::io {

/// (stamp in us, path) of every `*<extension>` file in `dir`, sorted by stamp. Throws InputError if
/// the folder is missing, holds no such file, a name is not a non-negative integer, or two files
/// share a stamp.
std::vector<std::pair<std::int64_t, std::string>> list_stamped_files(const std::string& dir,
                                                                     const std::string& extension);

/// A scan whose embedded stamp (scan.t_us) differs from its file name's by more than
/// `tolerance_sweeps` of its own sweep (at least 1 ms) is not what its name says, such as a
/// frozen radar driver re-writing an old scan under new names: throws InputError naming `path`.
void require_stamp_matches_name(const PolarScan& scan, std::int64_t name_t_us,
                                const std::string& path, double tolerance_sweeps);

}  // namespace tiro::io
