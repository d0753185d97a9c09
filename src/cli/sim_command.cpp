#include <cstdio>
#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "figures.hpp"
#include "progress.hpp"
#include "tiro/io/rosbag.hpp"
#include "tiro/sim/sim_config.hpp"

namespace tiro::cli {

Runner add_sim_command(CLI::App& app) {
  struct Args {
    std::string scenario = "red", season = "summer", config, out;
    std::uint64_t seed = 1;
    double duration = 0;
    std::vector<int> picture_scans;
    bool pictures = false, quiet = false, force = false;
    std::string compression = "zstd";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "sim", "Simulate a FoMo-format session (radar PNGs, 200 Hz IMU, ground truth)");
  cmd->add_option("--scenario", a->scenario, "red | orange | quarry")
      ->check(CLI::IsMember({"red", "orange", "quarry"}));
  cmd->add_option("--season", a->season, "summer | fall | winter | spring")
      ->check(CLI::IsMember({"summer", "fall", "winter", "spring"}));
  cmd->add_option("--seed", a->seed, "world, vehicle and sensor noise seed")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--config", a->config, "scenario YAML overriding the defaults");
  cmd->add_option("--duration", a->duration, "simulate only the first N seconds (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", a->out,
                  "session folder to write, or X.mcap for a ROS 2 bag (FoMo's topics, /tf_static, "
                  "ground truth beside it as X.mcap.gt_6dof.txt)")
      ->required();
  cmd->add_option("--compression", a->compression, "MCAP chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  cmd->add_flag("--pictures", a->pictures,
                "also write a top view and a Cartesian image of some scans");
  cmd->add_option("--picture-scan", a->picture_scans,
                  "scan indices for Cartesian images (default: a few)");
  cmd->add_flag("--quiet", a->quiet, "no progress bar");
  cmd->add_flag("--force", a->force, "replace the scans of an existing session folder");
  return [a]() {
    namespace fs = std::filesystem;
    if (fs::path(a->out).extension() == ".mcap") {
      if (fs::exists(a->out) && !a->force) {
        std::fprintf(stderr, "tiro sim: %s exists; use --force to replace it\n", a->out.c_str());
        return 2;
      }
      auto cfg = sim::make_simulator_config(a->scenario, a->season, a->seed, a->config);
      if (a->duration > 0) cfg.max_duration_s = a->duration;
      sim::Simulator simulator(cfg);
      ProgressBar bar("sim " + simulator.name(), simulator.num_scans(), !a->quiet);
      const auto compression = a->compression == "zstd"  ? io::McapWriter::Compression::kZstd
                               : a->compression == "lz4" ? io::McapWriter::Compression::kLz4
                                                         : io::McapWriter::Compression::kNone;
      io::write_mcap_session(simulator, a->out, compression, [&](std::size_t i, std::size_t n) {
        bar.update(i, std::to_string(n) + " scans");
      });
      std::printf("wrote %s: %zu scans, %.0f s (ground truth: %s.gt_6dof.txt)\n", a->out.c_str(),
                  simulator.num_scans(), simulator.truth().duration_s(), a->out.c_str());
      return 0;
    }
    const fs::path radar_dir = fs::path(a->out) / "navtech";
    if (fs::is_directory(radar_dir) && !fs::is_empty(radar_dir)) {
      if (!a->force) {
        std::fprintf(
            stderr,
            "tiro sim: %s already holds scans; use --force to replace them or pick another --out\n",
            radar_dir.c_str());
        return 2;
      }
      fs::remove_all(radar_dir);
    }
    auto cfg = sim::make_simulator_config(a->scenario, a->season, a->seed, a->config);
    if (a->duration > 0) cfg.max_duration_s = a->duration;
    sim::Simulator simulator(cfg);
    ProgressBar bar("sim " + simulator.name(), simulator.num_scans(), !a->quiet);
    simulator.write_session(
        a->out, [&](std::size_t i, std::size_t n) { bar.update(i, std::to_string(n) + " scans"); });
    std::ofstream(a->out + "/sim_config.yaml")
        << "# scenario: " << a->scenario << ", season: " << a->season << ", seed: " << a->seed
        << "\n"
        << sim::simulator_config_yaml(cfg) << "\n";
    std::printf("wrote %s: %zu scans, %.0f s, %.0f m path\n", a->out.c_str(), simulator.num_scans(),
                simulator.truth().duration_s(), simulator.path().length());
    if (a->pictures) write_sim_pictures(simulator, a->out, a->picture_scans);
    return 0;
  };
}

}  // namespace tiro::cli
