// `tiro`: radar-inertial odometry for high-tilt ground vehicles.
#include <cstdio>
#include <exception>
#include <map>

#include "commands.hpp"
#include "tiro/io/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tiro: tilt-aware radar-inertial odometry (simulate, run, evaluate, benchmark)"};
  app.require_subcommand(1);
  std::map<std::string, tiro::cli::Runner> runners;
  runners["eval"] = tiro::cli::add_eval_command(app);
  runners["sim"] = tiro::cli::add_sim_command(app);
  runners["run"] = tiro::cli::add_run_command(app);
  runners["demo"] = tiro::cli::add_demo_command(app);
  runners["bench"] = tiro::cli::add_bench_command(app);
  runners["imu-offset"] = tiro::cli::add_imu_offset_command(app);
  CLI11_PARSE(app, argc, argv);
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const tiro::io::InputError& e) {
    std::fprintf(stderr, "tiro: error: %s\n", e.what());
    return 2;
  } catch (const tiro::io::ConfigError& e) {
    std::fprintf(stderr, "tiro: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tiro: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
