#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro::test {

/// Where a real-data fixture is: $TIRO_FIXTURES, then tests/data/ (what the repository ships,
/// see tests/data/PROVENANCE.md), then ../shared/fixtures/ beside the clone. Returns the first
/// candidate that exists, or "" when none does.
inline std::string find_fixture(const std::string& rel) {
  std::vector<std::string> roots;
  if (const char* env = std::getenv("TIRO_FIXTURES")) roots.emplace_back(env);
  roots.emplace_back(std::string(TIRO_SOURCE_DIR) + "/tests/data");
  roots.emplace_back(std::string(TIRO_SOURCE_DIR) + "/../shared/fixtures");
  for (const auto& root : roots)
    if (std::filesystem::exists(root + "/" + rel)) return root + "/" + rel;
  return "";
}
/// Path of a fixture; a missing one gives a path that names it, so readers fail clearly.
inline std::string fixture(const std::string& rel) {
  const auto found = find_fixture(rel);
  return found.empty() ? "<missing fixture>/" + rel : found;
}
inline std::string missing_fixture_message(const std::string& rel) {
  return "fixture " + rel +
         " is not in this clone (not redistributable, see tests/data/PROVENANCE.md); put "
         "../shared/fixtures beside the clone or set TIRO_FIXTURES";
}

}  // namespace tiro::test

/// Skips the current test, with the reason, when a real-data fixture is absent.
#define TIRO_NEED_FIXTURE(rel)                                                    \
  do {                                                                            \
    if (::tiro::test::find_fixture(rel).empty())                                  \
      GTEST_SKIP() << "[fixture] " << ::tiro::test::missing_fixture_message(rel); \
  } while (0)

namespace tiro::test {

/// The message of the exception of type E that f throws, or "" when f returns.
/// An exception of another type propagates, so the test fails on it.
template <typename E = std::exception, typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

/// The folders temp_dir made in this process; all are removed when the test process ends.
std::vector<std::filesystem::path> temp_dirs_of_this_process();

/// Where temp_dir(name) puts its folder in this process: tiro_test_<name>_<pid> in the system's
/// temporary directory (temp_dirs_of_this_process reads the same pattern back).
inline std::filesystem::path temp_dir_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("tiro_test_" + name + "_" + std::to_string(::getpid()));
}

/// A fresh, empty temporary folder per test (removed with the others at the end of the process).
inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = temp_dir_path(name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

struct CommandResult {
  int exit_code;
  std::string output;
};
/// Runs a shell command, capturing what it writes to stdout (add 2>&1 for stderr too).
CommandResult run_command(const std::string& cmd);
/// Runs the tiro binary with arguments, capturing stdout+stderr.
CommandResult run_tiro(const std::string& args);

}  // namespace tiro::test

namespace tiro::test {

/// Every field of two polar scans is equal (the readers, the bag and the simulator must agree to
/// the last bit).
inline void expect_same_scan(const PolarScan& a, const PolarScan& b) {
  EXPECT_EQ(a.t_us, b.t_us);
  EXPECT_EQ(a.num_bins, b.num_bins);
  EXPECT_EQ(a.azimuth_t_us, b.azimuth_t_us);
  EXPECT_EQ(a.encoder, b.encoder);
  EXPECT_EQ(a.azimuth_rad, b.azimuth_rad);
  EXPECT_EQ(a.row_flag, b.row_flag);
  EXPECT_TRUE(a.intensity == b.intensity);
  EXPECT_EQ(a.range_resolution_m, b.range_resolution_m);
  EXPECT_EQ(a.range_offset_m, b.range_offset_m);
  EXPECT_EQ(a.encoder_per_rev, b.encoder_per_rev);
}

}  // namespace tiro::test
