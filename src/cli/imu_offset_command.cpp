#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "imu_offset.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

namespace tiro::cli {

Runner add_imu_offset_command(CLI::App& app) {
  struct Args {
    std::string session, sim, season = "winter", sim_config, out, format = "auto", calib;
    io::BagTopics topics;
    std::uint64_t seed = 1;
    ImuOffsetOptions opt;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "imu-offset",
      "Estimate the IMU-radar time offset of a recording (imu.time_offset_ms): tiro over its "
      "first seconds at trial offsets, keeping the one whose gyro agrees best with the radar");
  cmd->add_option("session", a->session, "recorded sequence (as for tiro run)");
  cmd->add_option("--format", a->format, "layout of SESSION; auto detects it")
      ->check(CLI::IsMember({"auto", "fomo", "boreas", "oxford", "rosbag"}));
  cmd->add_option("--radar-topic", a->topics.radar, "ROS 2 bags: radar topic (as for tiro run)");
  cmd->add_option("--imu-topic", a->topics.imu, "ROS 2 bags: IMU topic (as for tiro run)");
  cmd->add_option("--calib", a->calib, "ROS 2 bags: extrinsics from this transforms.json")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sim", a->sim, "a simulated scenario instead: red | orange | quarry")
      ->check(CLI::IsMember({"red", "orange", "quarry"}));
  cmd->add_option("--season", a->season, "simulated season")
      ->check(CLI::IsMember({"summer", "fall", "winter", "spring"}));
  cmd->add_option("--seed", a->seed, "simulator seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--sim-config", a->sim_config,
                  "scenario YAML for --sim (imu: {time_offset_ms: X} makes the IMU X ms late)");
  cmd->add_option("--config", a->opt.config_path, "odometry YAML on top of tiro's defaults");
  cmd->add_option("--seconds", a->opt.seconds,
                  "use the first N seconds (0 = all); they must hold some turns. Default 120")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-offset-ms", a->opt.max_offset_ms, "search +- this (default 200)")
      ->check(CLI::Range(10.0, 1000.0));
  cmd->add_option("--step-ms", a->opt.step_ms, "coarse step (default 50)")
      ->check(CLI::Range(5.0, 500.0));
  cmd->add_option("--out", a->out, "folder for the trial runs and imu_offset.json")->required();
  return [a]() {
    if (a->session.empty() == a->sim.empty()) {
      std::fprintf(stderr, "tiro imu-offset: give either a session folder or --sim SCENARIO\n");
      return 2;
    }
    ImuOffsetResult r;
    if (!a->sim.empty()) {
      auto cfg = sim::make_simulator_config(a->sim, a->season, a->seed, a->sim_config);
      if (a->opt.seconds > 0) cfg.max_duration_s = a->opt.seconds;
      const sim::Simulator simulator(cfg);
      r = estimate_imu_offset(simulator, a->opt, a->out);
    } else {
      io::SequenceFormat format = io::parse_sequence_format(a->format);
      if (format == io::SequenceFormat::kAuto) format = io::detect_sequence_format(a->session);
      const auto src = io::open_sequence(a->session, format, a->topics, a->calib);
      r = estimate_imu_offset(*src, a->opt, a->out);
    }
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
