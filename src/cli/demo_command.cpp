#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "figures.hpp"
#include "pipeline.hpp"
#include "tiro/sim/sim_config.hpp"

namespace tiro::cli {

Runner add_demo_command(CLI::App& app) {
  struct Args {
    std::string out = "out/demo", scenario = "quarry", season = "winter";
    std::uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "demo", "Simulate the embedded default sequence, run tiro, evaluate it and write the report");
  cmd->add_option("--out", a->out, "output folder");
  cmd->add_option("--scenario", a->scenario, "red | orange | quarry")
      ->check(CLI::IsMember({"red", "orange", "quarry"}));
  cmd->add_option("--season", a->season, "summer | fall | winter | spring")
      ->check(CLI::IsMember({"summer", "fall", "winter", "spring"}));
  cmd->add_option("--seed", a->seed, "seed")->check(CLI::NonNegativeNumber);
  return [a]() {
    namespace fs = std::filesystem;
    const std::string session = a->out + "/session";
    auto cfg = sim::make_simulator_config(a->scenario, a->season, a->seed);
    sim::Simulator simulator(cfg);
    std::printf("[1/3] simulating %s (%zu scans) into %s\n", simulator.name().c_str(),
                simulator.num_scans(), session.c_str());
    simulator.write_session(session);
    write_sim_pictures(simulator, session, {});
    std::printf("[2/3] running tiro on the written FoMo folder\n");
    RunOptions opt;
    opt.print_config = false;
    const std::string run_dir = a->out + "/run";
    io::FomoSource src(session);
    const RunSummary s = run_pipeline(src, opt, run_dir);
    std::printf("%s", format_summary(s).c_str());
    std::printf("[3/3] figures\n");
    run_figure_script({"run", run_dir});
    std::printf("report: %s/report.md (trajectory figure %s/trajectory.png)\n", run_dir.c_str(),
                run_dir.c_str());
    return s.error.empty() ? 0 : 2;
  };
}

}  // namespace tiro::cli
