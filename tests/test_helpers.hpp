#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace tiro::test {

inline std::string fixture(const std::string& rel) {
  return std::string(TIRO_FIXTURES_DIR) + "/" + rel;
}

/// A fresh, empty temporary folder per test.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() /
           ("tiro_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

struct CommandResult {
  int exit_code;
  std::string output;
};
/// Runs the tiro binary with arguments, capturing stdout+stderr.
CommandResult run_tiro(const std::string& args);

}  // namespace tiro::test
