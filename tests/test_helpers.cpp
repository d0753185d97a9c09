#include "test_helpers.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace tiro::test {

namespace {
// The folders temp_dir made in this test process (tiro_test_<name>_<pid>) are removed when it
// ends, so that repeated runs do not fill the temporary directory (a simulated bag alone is
// 450 MB). TIRO_KEEP_TEST_DIRS=1 keeps them for a look.
class RemoveTempDirs : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("TIRO_KEEP_TEST_DIRS")) return;
    for (const auto& dir : temp_dirs_of_this_process()) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveTempDirs =
    ::testing::AddGlobalTestEnvironment(new RemoveTempDirs);
}  // namespace

std::vector<std::filesystem::path> temp_dirs_of_this_process() {
  // temp_dir_path("") is <tmp>/<prefix>_<pid>: its name gives the prefix and this process's id.
  const std::string blank = temp_dir_path("").filename().string();
  const std::string prefix = blank.substr(0, blank.rfind('_')),
                    pid = blank.substr(blank.rfind('_') + 1);
  std::vector<std::filesystem::path> dirs;
  std::error_code ec;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path(), ec)) {
    const std::string name = e.path().filename().string();
    // tiro_test_<name>_<pid>: the prefix, then this process's id after the last '_'.
    const auto last = name.rfind('_');
    if (name.rfind(prefix, 0) == 0 && last >= prefix.size() && name.substr(last + 1) == pid)
      dirs.push_back(e.path());
  }
  return dirs;
}

CommandResult run_command(const std::string& cmd) {
  CommandResult r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CommandResult run_tiro(const std::string& args) {
  return run_command(std::string(TIRO_BINARY) + " " + args + " 2>&1");
}

}  // namespace tiro::test
