// Simulator speed: radar scans rendered per second (one core, 100 m simulated range).
#include <benchmark/benchmark.h>

#include "tiro/sim/sim_config.hpp"

namespace {

void BM_RenderScan(benchmark::State& st, const char* scenario, const char* season) {
  auto cfg = tiro::sim::make_simulator_config(scenario, season, 1);
  cfg.max_duration_s = 120;
  tiro::sim::Simulator sim(cfg);
  std::size_t i = 40;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sim.scan(i));
    i = 40 + (i + 7) % (sim.num_scans() - 40);
  }
  st.counters["scans_per_s"] =
      benchmark::Counter(double(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_RenderScan, red_summer, "red", "summer")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderScan, quarry_winter, "quarry", "winter")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderScan, orange_summer, "orange", "summer")->Unit(benchmark::kMillisecond);

}  // namespace
