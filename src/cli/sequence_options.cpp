#include "sequence_options.hpp"

#include <cstdio>

#include "tiro/io/error.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

namespace tiro::cli {

void add_sequence_options(CLI::App& cmd, SequenceArgs& a) {
  cmd.add_option("session", a.session,
                 "recorded sequence: a FoMo session folder (navtech/, vectornav.csv, calib/), a "
                 "Boreas or Oxford sequence folder (radar/), a ROS 2 bag (.mcap, .db3) or a "
                 "rosbag2 folder (metadata.yaml)");
  cmd.add_option("--format", a.format, "layout of SESSION; auto detects it and prints it")
      ->check(CLI::IsMember({"auto", "fomo", "boreas", "oxford", "rosbag"}));
  cmd.add_option("--radar-topic", a.topics.radar,
                 "ROS 2 bags: navtech_msgs/msg/RadarBScanMsg topic (default: FoMo's "
                 "/radar/b_scan_msg, else /navtech/b_scan_msg)");
  cmd.add_option("--imu-topic", a.topics.imu,
                 "ROS 2 bags: sensor_msgs/msg/Imu topic (default: FoMo's /vn100/data_raw, else "
                 "/vectornav/data_raw, else /imu/data; none found: radar-only)");
  cmd.add_option("--calib", a.calib,
                 "ROS 2 bags: extrinsics from this transforms.json instead of /tf_static")
      ->check(CLI::ExistingFile);
  cmd.add_option("--sim", a.sim, "a simulated scenario instead (streamed): red | orange | quarry")
      ->check(CLI::IsMember({"red", "orange", "quarry"}));
  cmd.add_option("--season", a.season, "simulated season")
      ->check(CLI::IsMember({"summer", "fall", "winter", "spring"}));
  cmd.add_option("--seed", a.seed, "simulator seed")->check(CLI::NonNegativeNumber);
  cmd.add_option("--sim-config", a.sim_config,
                 "scenario YAML for --sim (imu: {time_offset_ms: X} makes the IMU X ms late)");
}

std::unique_ptr<io::SequenceSource> open_source(const SequenceArgs& a, double max_duration_s,
                                                bool announce_format) {
  if (a.session.empty() == a.sim.empty())
    throw io::InputError("command line", a.sim.empty()
                                             ? "give a recorded sequence or --sim SCENARIO"
                                             : "give a recorded sequence or --sim, not both");
  if (!a.sim.empty()) {
    auto cfg = sim::make_simulator_config(a.sim, a.season, a.seed, a.sim_config);
    if (max_duration_s > 0) cfg.max_duration_s = max_duration_s;
    return std::make_unique<sim::Simulator>(cfg);
  }
  io::SequenceFormat format = io::parse_sequence_format(a.format);
  if (format == io::SequenceFormat::kAuto) {
    format = io::detect_sequence_format(a.session);
    if (announce_format)
      std::fprintf(stderr, "tiro: %s is a %s sequence (detected; --format forces one)\n",
                   a.session.c_str(), io::to_string(format).c_str());
  }
  return io::open_sequence(a.session, format, a.topics, a.calib);
}

}  // namespace tiro::cli
