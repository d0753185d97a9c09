#include <cstdio>

#include "commands.hpp"
#include "figures.hpp"
#include "pipeline.hpp"
#include "sequence_options.hpp"

namespace tiro::cli {

Runner add_run_command(CLI::App& app) {
  struct Args {
    SequenceArgs seq;
    std::string config, out, method = "tiro";
    double duration = 0;
    bool quiet = false, strict = false, no_report = false;
    int threads = 2;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "run", "Run odometry on a recorded sequence or on the simulator (streamed)");
  add_sequence_options(*cmd, a->seq);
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
    RunOptions opt;
    opt.method = a->method;
    opt.config_path = a->config;
    opt.progress = !a->quiet;
    opt.print_config = !a->quiet;
    opt.threads = a->threads;
    opt.strict = a->strict;
    const auto src = open_source(a->seq, a->duration, !a->quiet);
    const RunSummary s = run_pipeline(*src, opt, a->out);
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
