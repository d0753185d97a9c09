// Processing time per scan over the whole demo session (quarry, winter, seed 1: the session
// `scripts/demo.sh` runs), against the libpng decode of the same scans in the same run. Each
// scan is rendered, PNG-encoded and decoded outside the timed part; the estimator's own
// per-scan timer (ScanDiagnostics::ms_total, what diagnostics.csv reports) and a timed libpng
// decode of the scan's PNG give one sample each. Reported: the medians and their ratio, which
// is steadier than either on a noisy machine.
#include <benchmark/benchmark.h>
#include <png.h>

#include <algorithm>
#include <chrono>

#include "tiro/core/odometry.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/io/png.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/sim/sim_config.hpp"

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double libpng_decode_ms(const std::vector<std::uint8_t>& png) {
  const auto t0 = std::chrono::steady_clock::now();
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  png_image_begin_read_from_memory(&img, png.data(), png.size());
  img.format = PNG_FORMAT_GRAY;
  std::vector<std::uint8_t> px(PNG_IMAGE_SIZE(img));
  png_image_finish_read(&img, nullptr, px.data(), 0, nullptr);
  benchmark::DoNotOptimize(px.data());
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void BM_DemoSessionProcessing(benchmark::State& st) {
  const auto sim_cfg = tiro::sim::make_simulator_config("quarry", "winter", 1);
  const tiro::sim::Simulator sim(sim_cfg);
  const auto imu = sim.imu();
  for (auto _ : st) {
    st.PauseTiming();
    tiro::OdometryConfig cfg = tiro::io::odometry_preset("tiro");
    tiro::io::set_extrinsics(cfg, sim.calibration());
    tiro::Odometry odom(cfg);
    std::vector<double> processing_ms, libpng_ms;
    std::size_t next_imu = 0;
    for (std::size_t i = 0; i < sim.num_scans(); ++i) {
      const auto png = tiro::io::encode_png_gray8(tiro::io::polar_scan_to_image(sim.scan(i)));
      libpng_ms.push_back(libpng_decode_ms(png));
      const auto scan = tiro::io::polar_scan_from_image(tiro::io::decode_png_gray8(png, "scan"),
                                                        tiro::io::fomo_layout(), "scan");
      // As the run driver feeds it: the IMU up to the end of the sweep, plus one sample.
      while (next_imu < imu.size() && imu[next_imu].t_us <= scan.azimuth_t_us.back())
        odom.add_imu(imu[next_imu++]);
      if (next_imu < imu.size()) odom.add_imu(imu[next_imu++]);
      processing_ms.push_back(odom.add_scan(scan).diag.ms_total);
    }
    st.ResumeTiming();
    st.counters["scans"] = double(processing_ms.size());
    st.counters["processing_ms_median"] = median(processing_ms);
    st.counters["libpng_decode_ms_median"] = median(libpng_ms);
    st.counters["processing_over_libpng"] = median(processing_ms) / median(libpng_ms);
  }
}
BENCHMARK(BM_DemoSessionProcessing)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
