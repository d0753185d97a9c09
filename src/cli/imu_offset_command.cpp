#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "imu_offset.hpp"
#include "sequence_options.hpp"

namespace tiro::cli {

Runner add_imu_offset_command(CLI::App& app) {
  struct Args {
    SequenceArgs seq;
    std::string out;
    ImuOffsetOptions opt;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "imu-offset",
      "Estimate the IMU-radar time offset of a recording (imu.time_offset_ms): tiro over its "
      "first seconds at trial offsets, keeping the one whose gyro agrees best with the radar");
  add_sequence_options(*cmd, a->seq);
  cmd->add_option("--config", a->opt.config_path, "odometry YAML on top of tiro's defaults");
  cmd->add_option("--seconds", a->opt.seconds,
                  "use the first N seconds (0 = all); they must hold some turns. Default 120")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-offset-ms", a->opt.max_offset_ms, "search +- this (default 200)")
      ->check(CLI::Range(10.0, 1000.0));
  cmd->add_option("--step-ms", a->opt.step_ms, "coarse step (default 50)")
      ->check(CLI::Range(5.0, 500.0));
  cmd->add_flag("--full-grid", a->opt.full_grid,
                "try every coarse step in +-max (11 runs at the defaults) instead of walking "
                "downhill from 0 (5-8 runs)");
  cmd->add_option("--out", a->out, "folder for the trial runs and imu_offset.json")->required();
  return [a]() {
    // A recording is cut to the first --seconds by the estimator; the simulator is told at once.
    const auto src = open_source(a->seq, a->opt.seconds, false);
    const ImuOffsetResult r = estimate_imu_offset(*src, a->opt, a->out);
    nlohmann::json j = {{"ok", r.ok},
                        {"failure", r.failure},
                        {"offset_ms", r.offset_ms},
                        {"rise_pct", r.rise_pct},
                        {"trials", nlohmann::json::array()}};
    for (const auto& t : r.trials) {
      j["trials"].push_back({{"offset_ms", t.offset_ms},
                             {"rms_innovation_deg", t.rms_innovation_deg},
                             {"scans", t.scans}});
      std::printf("  offset %+7.1f ms: rms heading innovation %.5f deg over %d scans\n",
                  t.offset_ms, t.rms_innovation_deg, t.scans);
    }
    const std::string json_path = a->out + "/imu_offset.json";
    std::ofstream(json_path) << j.dump(1) << "\n";
    if (!r.ok) {
      std::fprintf(stderr, "tiro: no IMU time offset: %s\n", r.failure.c_str());
      return 3;
    }
    std::printf(
        "IMU time offset %+.0f ms (the IMU's stamps %s the radar's); the heading innovation "
        "rises %.0f %% %.0f ms either side\n  to use it: imu: {time_offset_ms: %.0f}   (%s)\n",
        r.offset_ms, r.offset_ms >= 0 ? "late against" : "early against", r.rise_pct,
        a->opt.step_ms, r.offset_ms, json_path.c_str());
    if (r.rise_pct < 5)
      std::fprintf(stderr,
                   "tiro: warning: the offset is poorly determined (the innovation rises only "
                   "%.1f %%): use a stretch with more turns (--seconds)\n",
                   r.rise_pct);
    return 0;
  };
}

}  // namespace tiro::cli
