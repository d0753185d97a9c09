// Decode and feature-extraction speed on the real FoMo scan (one core).
#include <benchmark/benchmark.h>
#include <png.h>

#include "tiro/core/kstrongest.hpp"
#include "tiro/io/polar_png.hpp"

namespace {
const std::string kScan =
    std::string(TIRO_FIXTURES_DIR) + "/fomo/red_2025-10-14-11-41/navtech/1760456485551626.png";

void BM_DecodeFomoScan(benchmark::State& st) {
  const auto bytes = tiro::io::read_file_bytes(kScan);
  for (auto _ : st) benchmark::DoNotOptimize(tiro::io::decode_png_gray8(bytes, kScan));
}
BENCHMARK(BM_DecodeFomoScan)->Unit(benchmark::kMillisecond);

void BM_DecodeFomoScanLibpng(benchmark::State& st) {
  std::vector<std::uint8_t> px;
  for (auto _ : st) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    png_image_begin_read_from_file(&img, kScan.c_str());
    img.format = PNG_FORMAT_GRAY;
    px.resize(PNG_IMAGE_SIZE(img));
    png_image_finish_read(&img, nullptr, px.data(), 0, nullptr);
    benchmark::DoNotOptimize(px.data());
  }
}
BENCHMARK(BM_DecodeFomoScanLibpng)->Unit(benchmark::kMillisecond);

void BM_ReadPolarScan(benchmark::State& st) {
  for (auto _ : st)
    benchmark::DoNotOptimize(tiro::io::read_polar_png(kScan, tiro::io::fomo_layout()));
}
BENCHMARK(BM_ReadPolarScan)->Unit(benchmark::kMillisecond);

void BM_KStrongest(benchmark::State& st) {
  const auto scan = tiro::io::read_polar_png(kScan, tiro::io::fomo_layout());
  tiro::KStrongestConfig cfg;
  std::size_t n = 0;
  for (auto _ : st) {
    auto pts = tiro::extract_k_strongest(scan, cfg);
    n = pts.size();
    benchmark::DoNotOptimize(pts.data());
  }
  st.counters["points"] = double(n);
}
BENCHMARK(BM_KStrongest)->Unit(benchmark::kMillisecond);

void BM_EncodeScanLevel1(benchmark::State& st) {
  const auto img = tiro::io::decode_png_gray8(tiro::io::read_file_bytes(kScan), kScan);
  for (auto _ : st) benchmark::DoNotOptimize(tiro::io::encode_png_gray8(img, 1));
}
BENCHMARK(BM_EncodeScanLevel1)->Unit(benchmark::kMillisecond);
}  // namespace
