// tiro imu-offset: the IMU-radar time offset from the heading innovations at trial offsets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "imu_offset.hpp"
#include "test_helpers.hpp"
#include "tiro/io/error.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

using namespace tiro;

namespace {

// Trials on a grid whose mean squared innovation is a parabola with its vertex at vertex_ms.
std::vector<cli::ImuOffsetTrial> parabola_trials(double vertex_ms, const std::vector<double>& at) {
  std::vector<cli::ImuOffsetTrial> t;
  for (double x : at) {
    const double d = (x - vertex_ms) / 50.0;
    t.push_back({x, std::sqrt(0.012 * 0.012 + 1e-4 * d * d), 400});
  }
  return t;
}

}  // namespace

TEST(ImuOffsetEstimate, FitFindsTheVertexBetweenTheTrials) {
  const auto r =
      cli::fit_offset_minimum(parabola_trials(37.0, {-100, -50, 0, 50, 100, 25, 75}), 50.0);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_NEAR(r.offset_ms, 37.0, 0.5);
  // One step from the vertex the mean square is 1.44e-4 + 1e-4: the rms rises by 31 %.
  EXPECT_NEAR(r.rise_pct, 100 * (std::sqrt(2.44 / 1.44) - 1), 0.5);
  EXPECT_EQ(r.trials.front().offset_ms, -100);  // sorted
}

TEST(ImuOffsetEstimate, FitRefusesAMinimumAtTheEndOfTheRangeOrAFlatCost) {
  const auto end = cli::fit_offset_minimum(parabola_trials(180.0, {-100, -50, 0, 50, 100}), 50.0);
  EXPECT_FALSE(end.ok);
  EXPECT_NE(end.failure.find("end of the searched offsets"), std::string::npos) << end.failure;
  // A W: the best trial in the middle, but its neighbours above the outer two, so the fitted
  // parabola opens downwards (noise, not an offset).
  const std::vector<cli::ImuOffsetTrial> flat = {{-50, 0.0190, 400},
                                                 {-25, 0.0201, 400},
                                                 {0, 0.0185, 400},
                                                 {25, 0.0201, 400},
                                                 {50, 0.0190, 400}};
  const auto w = cli::fit_offset_minimum(flat, 50.0);
  EXPECT_FALSE(w.ok);
  EXPECT_NE(w.failure.find("does not rise"), std::string::npos) << w.failure;
}

TEST(ImuOffsetEstimate, TheLowestCostIsTheSmallestInnovationAndTheFirstOfEquals) {
  const std::vector<cli::ImuOffsetTrial> trials = {
      {0, 0.0200, 400}, {50, 0.0150, 400}, {-50, 0.0150, 400}, {100, 0.0300, 400}};
  EXPECT_EQ(cli::lowest_cost(trials).offset_ms, 50);
  EXPECT_EQ(&cli::lowest_cost(trials), &trials[1]);  // a reference into the trials, no copy
}

// The rms innovation of a trial when the mean squared innovation is a parabola (a floor of
// 0.012 deg, rising 20 % at 50 ms) around `true_ms`, plus a narrow dip at `dip_ms`.
cli::ImuOffsetTrial synthetic_trial(double offset_ms, double true_ms, double dip_ms = 1e9) {
  const double e = (offset_ms - true_ms) / 50.0;
  double ms2 = 1.44e-4 * (1 + 0.44 * e * e);
  if (std::abs(offset_ms - dip_ms) < 1) ms2 = 1e-5;
  return {offset_ms, std::sqrt(ms2), 400};
}

TEST(ImuOffsetSearch, WalksDownhillFromZeroInFewerRunsThanTheGrid) {
  cli::ImuOffsetOptions opt;  // +-200 ms in steps of 50
  for (const double true_ms : {-130.0, -20.0, 0.0, 40.0, 160.0}) {
    std::vector<double> tried;
    const auto r = cli::search_offset(
        [&](double x) {
          tried.push_back(x);
          return synthetic_trial(x, true_ms);
        },
        opt);
    ASSERT_TRUE(r.ok) << true_ms << ": " << r.failure;
    EXPECT_NEAR(r.offset_ms, true_ms, 0.5);
    // No offset twice; 0 and one step either side, one step more per step the best lies out,
    // and half a step either side of it.
    std::sort(tried.begin(), tried.end());
    EXPECT_EQ(std::adjacent_find(tried.begin(), tried.end()), tried.end());
    const int out = int(std::lround(std::abs(true_ms) / 50.0));  // coarse steps to the best
    EXPECT_EQ(int(tried.size()), 5 + out) << true_ms;
  }
  // A true offset past the range: the walk stops at its end and says so.
  const auto far = cli::search_offset([](double x) { return synthetic_trial(x, 260); }, opt);
  EXPECT_FALSE(far.ok);
  EXPECT_NE(far.failure.find("end of the searched offsets"), std::string::npos) << far.failure;
  // A deeper dip far from where the walk settles: only the full grid finds it.
  const auto walked = cli::search_offset([](double x) { return synthetic_trial(x, 0, -150); }, opt);
  ASSERT_TRUE(walked.ok) << walked.failure;
  EXPECT_NEAR(walked.offset_ms, 0, 0.5);
  opt.full_grid = true;
  int runs = 0;
  const auto grid = cli::search_offset(
      [&](double x) {
        ++runs;
        return synthetic_trial(x, 0, -150);
      },
      opt);
  EXPECT_EQ(runs, 11);  // 9 coarse, 2 refined
  EXPECT_EQ(cli::lowest_cost(grid.trials).offset_ms, -150);
}

// Scans whose heading innovation is k x the change of a wandering heading rate plus noise.
cli::ImuClockCheck clock_check_of(double k, int scans, int unregistered_every = 0) {
  cli::ImuClockCheck check;
  std::uint32_t state = 12345;
  const auto uniform = [&] {  // deterministic, in [-1, 1)
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 23) - 1.0;
  };
  double rate = 0, previous = 0;
  for (int i = 0; i < scans; ++i) {
    rate = 0.9 * rate + 5.0 * uniform();
    const double innovation = k * (rate - previous) + 0.02 * uniform();
    previous = rate;
    check.add(unregistered_every == 0 || i % unregistered_every != 0, rate, innovation);
  }
  return check;
}

TEST(ImuClockCheck, WarnsLateOrEarlyOnlyWhenTheInnovationFollowsTheRateChanges) {
  const auto late = clock_check_of(+0.002, 400), early = clock_check_of(-0.002, 400);
  const auto synchronised = clock_check_of(0.0, 400);
  EXPECT_EQ(late.pairs(), 399);
  EXPECT_GT(late.correlation(), 0.3);
  EXPECT_LT(early.correlation(), -0.3);
  EXPECT_LT(std::abs(synchronised.correlation()), 0.1);
  ASSERT_TRUE(late.warning().has_value());
  EXPECT_NE(late.warning()->find("looks late"), std::string::npos) << *late.warning();
  ASSERT_TRUE(early.warning().has_value());
  EXPECT_NE(early.warning()->find("looks early"), std::string::npos) << *early.warning();
  EXPECT_FALSE(synchronised.warning().has_value());
  // Too few scans to tell: no warning, whatever the correlation.
  EXPECT_FALSE(clock_check_of(+0.002, 150).warning().has_value());
  // A scan not registered at its own tilt breaks the chain: no pair across it.
  const auto broken = clock_check_of(+0.002, 400, 10);
  EXPECT_EQ(broken.pairs(), 320);
  // The rms heading innovation counts every registered scan, paired or not.
  EXPECT_EQ(broken.registered_scans(), 360);
  cli::ImuClockCheck three;
  three.add(true, 0, 0.03);
  three.add(false, 0, 5.0);  // not registered: not in the rms
  three.add(true, 0, -0.04);
  three.add(true, 0, 0.0);
  EXPECT_EQ(three.registered_scans(), 3);
  EXPECT_NEAR(three.rms_innovation_deg(), std::sqrt((0.03 * 0.03 + 0.04 * 0.04) / 3), 1e-12);
  EXPECT_EQ(cli::ImuClockCheck().rms_innovation_deg(), 0.0);
}

TEST(ImuOffsetEstimate, RecoversASimulatedImuClockRunningLate) {
  // Red streets, the IMU's stamps 40 ms late (the scenario YAML's imu.time_offset_ms, as `tiro
  // imu-offset --sim red --sim-config` reads it), streamed: 90 s written as a FoMo folder would
  // be 470 MB of PNG. Searched within +-100 ms in steps of 50: the walk from 0 tries 0 and +-50,
  // then +100 (+50 was the lowest), then 25 and 75 ms: 6 runs (the grid would take 7).
  const auto dir = test::temp_dir("imu_late");
  const auto yaml = dir / "late.yaml";
  std::ofstream(yaml) << "imu: {time_offset_ms: 40}\n";
  auto cfg = sim::make_simulator_config("red", "summer", 4, yaml.string());
  cfg.max_duration_s = 90;
  const sim::Simulator src(cfg);
  cli::ImuOffsetOptions opt;
  opt.seconds = 0;
  opt.max_offset_ms = 100;
  opt.step_ms = 50;
  const auto r = cli::estimate_imu_offset(src, opt, (dir / "trials").string());
  for (const auto& t : r.trials)
    std::printf("offset %+6.1f ms: rms heading innovation %.5f deg\n", t.offset_ms,
                t.rms_innovation_deg);
  ASSERT_TRUE(r.ok) << r.failure;
  std::printf("estimated %+.1f ms (true +40), rise %.0f %%\n", r.offset_ms, r.rise_pct);
  EXPECT_EQ(r.trials.size(), 6u);
  // Measured on 10 cases of both worlds: within 13 ms of the truth wherever the innovation rose
  // by 5 % or more one step away (docs/benchmark.md, session 29).
  EXPECT_NEAR(r.offset_ms, 40.0, 15.0);
  EXPECT_GT(r.rise_pct, 5.0);
}

TEST(ImuOffsetEstimate, ASourceWithoutAnImuIsRefusedByName) {
  // A Boreas-layout sequence has no IMU log.
  struct NoImu : io::SequenceSource {
    std::string name() const override { return "radar-only-sequence"; }
    std::size_t num_scans() const override { return 0; }
    PolarScan scan(std::size_t) const override { return {}; }
    std::vector<ImuSample> imu() const override { return {}; }
    bool has_imu() const override { return false; }
    io::FrameTree calibration() const override { return {}; }
    std::optional<Trajectory> ground_truth() const override { return std::nullopt; }
  } src;
  const auto msg =
      test::error_of([&] { cli::estimate_imu_offset(src, {}, test::temp_dir("no_imu").string()); });
  EXPECT_NE(msg.find("radar-only-sequence"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no IMU"), std::string::npos) << msg;
}
