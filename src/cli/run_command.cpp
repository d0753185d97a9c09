#include <cstdio>

#include "commands.hpp"
#include "figures.hpp"
#include "pipeline.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/sim/sim_config.hpp"

namespace tiro::cli {

Runner add_run_command(CLI::App& app) {
  struct Args {
    std::string session, sim, season = "winter", config, sim_config, out, method = "tiro";
    std::string format = "auto", calib;
    io::BagTopics topics;
    std::uint64_t seed = 1;
    double duration = 0;
    bool quiet = false, strict = false, no_report = false;
    int threads = 2;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "run", "Run odometry on a FoMo session folder or on the simulator (streamed)");
  cmd->add_option("session", a->session,
                  "recorded sequence: a FoMo session folder (navtech/, vectornav.csv, calib/), a "
                  "Boreas or Oxford sequence folder (radar/), a ROS 2 bag (.mcap, .db3) or a "
                  "rosbag2 folder (metadata.yaml)");
  cmd->add_option("--format", a->format, "layout of SESSION; auto detects it and prints it")
      ->check(CLI::IsMember({"auto", "fomo", "boreas", "oxford", "rosbag"}));
  cmd->add_option("--radar-topic", a->topics.radar,
                  "ROS 2 bags: navtech_msgs/msg/RadarBScanMsg topic (default: FoMo's "
                  "/radar/b_scan_msg, else /navtech/b_scan_msg)");
  cmd->add_option("--imu-topic", a->topics.imu,
                  "ROS 2 bags: sensor_msgs/msg/Imu topic (default: FoMo's /vn100/data_raw, else "
                  "/vectornav/data_raw, else /imu/data; none found: radar-only)");
  cmd->add_option("--calib", a->calib,
                  "ROS 2 bags: extrinsics from this transforms.json instead of /tf_static")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sim", a->sim, "stream a simulated scenario instead: red | orange | quarry")
      ->check(CLI::IsMember({"red", "orange", "quarry"}));
  cmd->add_option("--season", a->season, "simulated season")
      ->check(CLI::IsMember({"summer", "fall", "winter", "spring"}));
  cmd->add_option("--seed", a->seed, "simulator seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--sim-config", a->sim_config, "scenario YAML for --sim");
  cmd->add_option("--duration", a->duration, "simulate only the first N seconds (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--config", a->config, "odometry YAML on top of the method's defaults");
  std::string methods;
  for (const auto& m : all_method_names()) methods += (methods.empty() ? "" : " | ") + m;
  cmd->add_option("--method", a->method, "method: " + methods)
      ->check(CLI::IsMember(all_method_names()));
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_flag("--quiet", a->quiet, "no progress bar, no config echo");
  cmd->add_option("--threads", a->threads,
                  "1: decode and estimate one after the other; N > 1: decode ahead on N - 1 "
                  "threads (same trajectory, bit for bit)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--strict", a->strict,
                "stop at the first unreadable, repeated or out-of-order scan instead of skipping "
                "it with a warning");
  cmd->add_flag("--no-report", a->no_report,
                "skip report.md and its figures (trajectory.png with the scan statuses, "
                "side_view.png, attitude.png; drawn by matplotlib)");
  return [a]() {
    if (a->session.empty() == a->sim.empty()) {
      std::fprintf(stderr, "tiro run: give either a session folder or --sim SCENARIO\n");
      return 2;
    }
    RunOptions opt;
    opt.method = a->method;
    opt.config_path = a->config;
    opt.progress = !a->quiet;
    opt.print_config = !a->quiet;
    opt.threads = a->threads;
    opt.strict = a->strict;
    RunSummary s;
    if (!a->sim.empty()) {
      auto cfg = sim::make_simulator_config(a->sim, a->season, a->seed, a->sim_config);
      if (a->duration > 0) cfg.max_duration_s = a->duration;
      sim::Simulator simulator(cfg);
      s = run_pipeline(simulator, opt, a->out);
    } else {
      io::SequenceFormat format = io::parse_sequence_format(a->format);
      if (format == io::SequenceFormat::kAuto) {
        format = io::detect_sequence_format(a->session);
        if (!a->quiet)
          std::fprintf(stderr, "tiro: %s is a %s sequence (detected; --format forces one)\n",
                       a->session.c_str(), io::to_string(format).c_str());
      }
      const auto src = io::open_sequence(a->session, format, a->topics, a->calib);
      s = run_pipeline(*src, opt, a->out);
    }
    std::printf("%s", format_summary(s).c_str());
    std::printf(
        "  wrote %s/{trajectory.tum,trajectory.kitti,diagnostics.csv,config.yaml,summary.json}\n",
        a->out.c_str());
    // The figures are a convenience: without matplotlib the run still succeeds.
    if (!a->no_report && run_figure_script({"run", a->out}))
      std::printf("  report: %s/report.md\n", a->out.c_str());
    if (!s.error.empty()) {
      std::fprintf(stderr, "tiro: error: %s\n", s.error.c_str());
      return 2;
    }
    return 0;
  };
}

}  // namespace tiro::cli
