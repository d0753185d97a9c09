// What `tiro run` and `tiro imu-offset` read: a recorded sequence or a simulated scenario, with
// the same options and the same checks in both.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "tiro/io/open_sequence.hpp"

namespace tiro::cli {

struct SequenceArgs {
  std::string session;  ///< recorded sequence (folder or bag); empty with --sim
  std::string format = "auto";
  io::BagTopics topics;
  std::string calib;  ///< ROS 2 bags: transforms.json instead of /tf_static
  std::string sim;    ///< simulated scenario; empty with a session
  std::string season = "winter";
  std::uint64_t seed = 1;
  std::string sim_config;
};

/// Registers SESSION, --format, --radar-topic, --imu-topic, --calib, --sim, --season, --seed and
/// --sim-config on `cmd`, writing into `args` (which must outlive the parse).
void add_sequence_options(CLI::App& cmd, SequenceArgs& args);

/// Opens what `args` names: the recorded sequence, or the simulator for at most max_duration_s
/// (0 = the scenario's whole run). Throws io::InputError when both or neither are given;
/// announce_format prints an auto-detected format to stderr.
std::unique_ptr<io::SequenceSource> open_source(const SequenceArgs& args, double max_duration_s,
                                                bool announce_format);

}  // namespace tiro::cli
