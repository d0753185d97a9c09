// Subcommands of the `tiro` program. Each registers its options on the CLI11 app and returns a
// function that runs it (returning the process exit code).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace tiro::cli {

using Runner = std::function<int()>;
Runner add_eval_command(CLI::App& app);
Runner add_sim_command(CLI::App& app);
Runner add_run_command(CLI::App& app);
Runner add_demo_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);
Runner add_imu_offset_command(CLI::App& app);

}  // namespace tiro::cli
