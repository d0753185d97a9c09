// The test processes clean up after themselves: what temp_dir made is gone when the process ends.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_helpers.hpp"

namespace tiro {
namespace fs = std::filesystem;

// Only does something when the test below runs it in a child process: makes a folder with a file
// in it and prints its path.
TEST(TempDirs, ProbeMakesAFolder) {
  if (!std::getenv("TIRO_TEMP_DIR_PROBE")) GTEST_SKIP() << "run by TempDirs.AreRemovedWhen...";
  const auto dir = test::temp_dir("probe");
  std::ofstream(dir / "file.txt") << "left behind?\n";
  EXPECT_EQ(test::temp_dirs_of_this_process().size(), 1u);
  std::printf("PROBE_DIR=%s\n", dir.string().c_str());
}

TEST(TempDirs, AreRemovedWhenTheTestProcessEnds) {
  // This test binary again, by its own path (popen's shell would read /proc/self as itself).
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const std::string cmd =
      "TIRO_TEMP_DIR_PROBE=1 '" + self + "' --gtest_filter=TempDirs.Probe* 2>&1";
  const auto [exit_code, output] = test::run_command(cmd);
  ASSERT_EQ(exit_code, 0) << output;
  const auto at = output.find("PROBE_DIR=");
  ASSERT_NE(at, std::string::npos) << output;
  const fs::path dir = output.substr(at + 10, output.find('\n', at) - at - 10);
  EXPECT_NE(dir.filename().string().find("tiro_test_probe_"), std::string::npos) << dir;
  EXPECT_FALSE(fs::exists(dir)) << dir << " was left behind";
}

// tests/scratch_disk_locks.cmake names the tests that take turns on the temporary directory.
// ctest says nothing of a name it does not know, so a renamed test would silently lose its lock:
// every GoogleTest name in that file must be a test of this binary.
TEST(ScratchDiskLocks, EveryTestTheLockFileNamesExists) {
  std::ifstream in(std::string(TIRO_SOURCE_DIR) + "/tests/scratch_disk_locks.cmake");
  ASSERT_TRUE(in.good());
  std::string word;
  bool in_list = false;
  int named = 0;
  while (in >> word) {
    if (word == "set_tests_properties(") {
      in_list = true;
    } else if (word == "PROPERTIES") {
      in_list = false;
    } else if (in_list) {
      const auto dot = word.find('.');
      ASSERT_NE(dot, std::string::npos) << word << " is not a GoogleTest name (Suite.Test)";
      bool found = false;
      const auto& unit = *::testing::UnitTest::GetInstance();
      for (int i = 0; i < unit.total_test_suite_count() && !found; ++i) {
        const auto& suite = *unit.GetTestSuite(i);
        if (word.compare(0, dot, suite.name()) != 0 || std::strlen(suite.name()) != dot) continue;
        for (int j = 0; j < suite.total_test_count() && !found; ++j)
          found = word.substr(dot + 1) == suite.GetTestInfo(j)->name();
      }
      EXPECT_TRUE(found) << word << " is in scratch_disk_locks.cmake but is no test";
      ++named;
    }
  }
  EXPECT_GE(named, 3);
}

}  // namespace tiro
