#include "tiro/io/open_sequence.hpp"

#include <filesystem>

#include "tiro/io/error.hpp"
#include "tiro/io/fomo_source.hpp"
#include "tiro/io/polar_datasets.hpp"
#include "tiro/io/rosbag.hpp"

namespace fs = std::filesystem;

namespace tiro::io {

SequenceFormat parse_sequence_format(const std::string& name) {
  if (name == "auto") return SequenceFormat::kAuto;
  if (name == "fomo") return SequenceFormat::kFomo;
  if (name == "boreas") return SequenceFormat::kBoreas;
  if (name == "oxford") return SequenceFormat::kOxford;
  if (name == "rosbag") return SequenceFormat::kRosbag;
  throw ConfigError("unknown sequence format '" + name +
                    "' (expected auto, fomo, boreas, oxford or rosbag)");
}

std::string to_string(SequenceFormat f) {
  switch (f) {
    case SequenceFormat::kAuto:
      return "auto";
    case SequenceFormat::kFomo:
      return "fomo";
    case SequenceFormat::kBoreas:
      return "boreas";
    case SequenceFormat::kOxford:
      return "oxford";
    case SequenceFormat::kRosbag:
      return "rosbag";
  }
  return "?";
}

SequenceFormat detect_sequence_format(const std::string& path) {
  const fs::path p(path);
  if (!fs::exists(p)) throw InputError(path, "does not exist");
  if (fs::is_regular_file(p)) {
    if (p.extension() == ".mcap" || p.extension() == ".db3") return SequenceFormat::kRosbag;
    throw InputError(path, "a file that is not a ROS 2 bag (.mcap or .db3); give a folder");
  }
  if (fs::exists(p / "metadata.yaml")) return SequenceFormat::kRosbag;
  if (fs::is_directory(p / "navtech")) return SequenceFormat::kFomo;
  if (fs::is_directory(p / "radar")) {
    if (fs::is_directory(p / "calib") || fs::is_directory(p / "applanix"))
      return SequenceFormat::kBoreas;
    if (fs::exists(p / "radar.timestamps") || fs::is_directory(p / "gt"))
      return SequenceFormat::kOxford;
    throw InputError(path,
                     "has radar/ but neither Boreas's calib/ or applanix/ nor Oxford's "
                     "radar.timestamps or gt/: pass --format boreas or --format oxford");
  }
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_regular_file() && (e.path().extension() == ".mcap" || e.path().extension() == ".db3"))
      return SequenceFormat::kRosbag;
  throw InputError(path,
                   "not a known sequence layout (looked for navtech/ (FoMo), radar/ (Boreas, "
                   "Oxford), metadata.yaml or .mcap/.db3 files (ROS 2 bag))");
}

std::unique_ptr<SequenceSource> open_sequence(const std::string& path, SequenceFormat format,
                                              const BagTopics& topics,
                                              const std::string& calib_path) {
  if (format == SequenceFormat::kAuto) format = detect_sequence_format(path);
  switch (format) {
    case SequenceFormat::kFomo:
      return std::make_unique<FomoSource>(path);
    case SequenceFormat::kBoreas:
      return std::make_unique<BoreasSource>(path);
    case SequenceFormat::kOxford:
      return std::make_unique<OxfordSource>(path);
    case SequenceFormat::kRosbag:
      return std::make_unique<RosbagSource>(path, topics, calib_path);
    case SequenceFormat::kAuto:
      break;
  }
  throw InputError(path, "no reader for this format");
}

}  // namespace tiro::io
