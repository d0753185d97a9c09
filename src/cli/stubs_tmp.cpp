#include "commands.hpp"
namespace tiro::cli {
Runner add_sim_command(CLI::App& app) { app.add_subcommand("sim", "(not yet)"); return [] { return 1; }; }
Runner add_run_command(CLI::App& app) { app.add_subcommand("run", "(not yet)"); return [] { return 1; }; }
Runner add_demo_command(CLI::App& app) { app.add_subcommand("demo", "(not yet)"); return [] { return 1; }; }
Runner add_bench_command(CLI::App& app) { app.add_subcommand("bench", "(not yet)"); return [] { return 1; }; }
}
