#include "commands.hpp"

namespace tiro::cli {

Runner add_bench_command(CLI::App& app) {
  app.add_subcommand("bench", "Benchmark methods x sequences (see issue 5; not implemented yet)");
  return [] {
    std::fprintf(stderr, "tiro bench: not implemented yet\n");
    return 1;
  };
}

}  // namespace tiro::cli
