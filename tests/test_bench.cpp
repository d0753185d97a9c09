// `tiro bench --variant`: a method under another configuration, run beside the presets, named
// apart in the results, and never resumed from runs made with another configuration.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test_helpers.hpp"

namespace fs = std::filesystem;

namespace {

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first 20 s of the quick suite: the vehicle is moving for the last ten of them.
std::string quick_bench(const fs::path& out, const std::string& extra) {
  return "bench --quick --duration 20 --methods tiro --no-report --jobs 2 --out " + out.string() +
         " " + extra;
}

}  // namespace

TEST(Bench, VariantRunsItsConfigurationUnderItsOwnName) {
  const auto dir = tiro::test::temp_dir("bench_variant");
  const auto cfg = dir / "one_iteration.yaml";
  std::ofstream(cfg) << "registration:\n  max_iterations: 1\n";
  const auto out = dir / "out";
  auto r = tiro::test::run_tiro(quick_bench(out, "--variant one=tiro:" + cfg.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::ifstream csv(out / "results.csv");
  std::string line;
  std::getline(csv, line);
  int tiro_rows = 0, variant_rows = 0;
  while (std::getline(csv, line)) {
    tiro_rows += line.rfind("tiro,", 0) == 0;
    variant_rows += line.rfind("one,", 0) == 0;
  }
  EXPECT_EQ(tiro_rows, 2);
  EXPECT_EQ(variant_rows, 2);

  int compared = 0;
  for (const auto& seq : fs::directory_iterator(out / "runs")) {
    if (!seq.is_directory()) continue;
    // The cut sequences are kept apart from the full ones.
    EXPECT_NE(seq.path().filename().string().find("_first20s"), std::string::npos);
    const auto variant = seq.path() / "one", preset = seq.path() / "tiro";
    EXPECT_NE(text_of(variant / "config.yaml").find("max_iterations: 1\n"), std::string::npos);
    EXPECT_EQ(text_of(preset / "config.yaml").find("max_iterations: 1\n"), std::string::npos);
    const auto summary = nlohmann::json::parse(text_of(variant / "summary.json"));
    EXPECT_EQ(summary.value("method", ""), "one");
    // One ICP iteration per scan cannot give the preset's trajectory: the option was applied.
    EXPECT_NE(text_of(variant / "trajectory.tum"), text_of(preset / "trajectory.tum"));
    ++compared;
  }
  EXPECT_EQ(compared, 2);

  // Resuming with the same file redoes nothing; with another file under the name, it refuses.
  r = tiro::test::run_tiro(quick_bench(out, "--variant one=tiro:" + cfg.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(4 resumed)"), std::string::npos) << r.output;
  std::ofstream(cfg) << "registration:\n  max_iterations: 2\n";
  r = tiro::test::run_tiro(quick_bench(out, "--variant one=tiro:" + cfg.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("holds another configuration for 'one'"), std::string::npos) << r.output;
}

TEST(Bench, BadVariantsAreRefusedBeforeAnyRun) {
  const auto dir = tiro::test::temp_dir("bench_bad_variant");
  const auto good = dir / "good.yaml", typo = dir / "typo.yaml";
  std::ofstream(good) << "registration:\n  max_iterations: 2\n";
  std::ofstream(typo) << "registration:\n  max_iteration: 2\n";
  const auto out = dir / "out";
  const std::pair<std::string, std::string> cases[] = {
      {"tiro=tiro:" + good.string(), "the name 'tiro' is a method's"},
      {"x=nosuch:" + good.string(), "unknown method 'nosuch'"},
      {"x=tiro:" + (dir / "missing.yaml").string(), "missing.yaml not found"},
      {"x=tiro:" + typo.string(), "registration.max_iteration"},
      {"x=cfear:" + good.string(), "unknown configuration key(s): registration"},
      {"x tiro", "expected NAME=METHOD:FILE"},
      {"a/b=tiro:" + good.string(), "must be letters, digits"},
  };
  for (const auto& [spec, message] : cases) {
    const auto r = tiro::test::run_tiro(quick_bench(out, "--variant '" + spec + "'"));
    EXPECT_EQ(r.exit_code, 2) << spec << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << spec << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out / "runs")) << spec << ": it ran";
  }
  const auto r = tiro::test::run_tiro(
      quick_bench(out, "--variant x=tiro:" + good.string() + " --variant x=tiro:" + good.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("the name is given twice"), std::string::npos) << r.output;
}
