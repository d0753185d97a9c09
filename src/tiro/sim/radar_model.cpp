#include "tiro/sim/radar_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tiro::sim {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr std::size_t kNoiseBank = 1 << 20;
}  // namespace

RadarRenderer::RadarRenderer(const World& world, RadarModelConfig cfg, std::uint64_t seed)
    : world_(world), cfg_(std::move(cfg)), seed_(seed) {
  std::mt19937_64 rng(seed * 1000003 + 17);
  std::normal_distribution<double> N(0, 1);
  // Correlated receiver noise: white noise through a Gaussian kernel, rescaled to unit variance.
  std::vector<float> white(kNoiseBank);
  for (auto& w : white) w = float(N(rng));
  const double sc = std::max(0.3, cfg_.noise_correlation_bins);
  const int half = int(std::ceil(3 * sc));
  std::vector<double> k(2 * half + 1);
  double k2 = 0;
  for (int i = -half; i <= half; ++i) {
    k[i + half] = std::exp(-0.5 * i * i / (sc * sc));
    k2 += k[i + half] * k[i + half];
  }
  noise_bank_.resize(kNoiseBank);
  for (std::size_t i = 0; i < kNoiseBank; ++i) {
    double s = 0;
    for (int j = -half; j <= half; ++j) s += k[j + half] * white[(i + kNoiseBank + j) % kNoiseBank];
    noise_bank_[i] = float(s / std::sqrt(k2));
  }
  std::exponential_distribution<double> E(1.0);
  speckle_bank_.resize(1 << 16);
  for (auto& v : speckle_bank_) v = float(E(rng));
  if (cfg_.elevation_offsets_deg.size() > 1)
    elevation_step_rad_ =
        std::abs(cfg_.elevation_offsets_deg[1] - cfg_.elevation_offsets_deg[0]) * kPi / 180;
  floor_.resize(cfg_.bins);
  for (int b = 0; b < cfg_.bins; ++b) {
    const double r = b * cfg_.bin_m;
    floor_[b] = float(std::max(cfg_.noise_floor_min_counts,
                               cfg_.noise_floor_counts - cfg_.noise_floor_slope_per_m * r) +
                      cfg_.leakage_counts * std::exp(-r / cfg_.leakage_range_m));
  }
  const double side = std::pow(10.0, cfg_.sidelobe_db / 10.0);
  kernel_.resize(2 * cfg_.sidelobe_bins + 1);
  for (int i = -cfg_.sidelobe_bins; i <= cfg_.sidelobe_bins; ++i) {
    const double main = std::exp(-0.5 * i * i / (cfg_.spread_sigma_bins * cfg_.spread_sigma_bins));
    kernel_[i + cfg_.sidelobe_bins] =
        float(main + side * std::exp(-std::abs(i) / (0.4 * cfg_.sidelobe_bins)));
  }
  // Beam pattern: two-way Gaussian gains (power), horizontal rays spread over the beam width.
  const double sv = cfg_.vertical_hpbw_deg / 2.3548, sh = cfg_.horizontal_beam_deg / 2.3548;
  for (int h = 0; h < cfg_.horizontal_rays; ++h) {
    const double az = cfg_.horizontal_rays == 1 ? 0.0
                                                : (-0.5 + double(h) / (cfg_.horizontal_rays - 1)) *
                                                      cfg_.horizontal_beam_deg * 0.7;
    for (double e : cfg_.elevation_offsets_deg) {
      const double g =
          std::exp(-0.5 * (e * e) / (sv * sv)) * std::exp(-0.5 * (az * az) / (sh * sh));
      rays_.push_back({az * kPi / 180, e * kPi / 180, g * g / cfg_.horizontal_rays});
    }
  }
}

PolarScan RadarRenderer::render(const GroundTruth& gt, const Eigen::Isometry3d& T_base_radar,
                                double t_start_s, std::int64_t t0_us, std::uint64_t index) const {
  std::mt19937_64 rng(seed_ * 0x9E3779B97F4A7C15ULL + index * 2654435761ULL + 5);
  std::uniform_real_distribution<double> U(0, 1);
  std::exponential_distribution<double> speckle(1.0);
  PolarScan scan;
  scan.num_bins = cfg_.bins;
  scan.range_resolution_m = cfg_.bin_m;
  scan.encoder_per_rev = cfg_.encoder_per_rev;
  const int A = cfg_.azimuths;
  scan.azimuth_t_us.resize(A);
  scan.encoder.resize(A);
  scan.azimuth_rad.resize(A);
  scan.row_flag.assign(A, 0);
  scan.intensity.resize(std::size_t(A) * cfg_.bins);
  const int enc_step = cfg_.encoder_per_rev / A;
  const int enc_offset = int(U(rng) * enc_step);  // start offset varies from scan to scan
  const double row_dt = 1.0 / (cfg_.rotation_hz * A);
  const int sim_bins =
      std::min(cfg_.bins, int(cfg_.simulated_range_m / cfg_.bin_m) + cfg_.sidelobe_bins + 1);
  std::vector<float> power(sim_bins + 2 * cfg_.sidelobe_bins + 2);
  std::vector<RayHit> hits;
  const double to_counts = 10.0 / cfg_.db_per_count;
  const double ghost = std::pow(10.0, cfg_.multipath_db / 10.0);
  const double clutter = std::pow(10.0, cfg_.ground_clutter_db / 10.0);
  std::size_t sp = std::size_t(U(rng) * 65536);
  std::int64_t prev_t = std::numeric_limits<std::int64_t>::min();
  for (int a = 0; a < A; ++a) {
    const double t = t_start_s + a * row_dt;
    std::int64_t tu =
        t0_us + std::llround((t + (U(rng) - 0.5) * 2e-6 * cfg_.timestamp_jitter_us) * 1e6);
    if (tu <= prev_t) tu = prev_t + 1;
    prev_t = tu;
    scan.azimuth_t_us[a] = tu;
    const int enc = (enc_offset + a * enc_step) % cfg_.encoder_per_rev;
    scan.encoder[a] = std::uint16_t(enc);
    // The rendering keeps its own expression (changing it would move every simulated number by
    // rounding); the scan carries the readers' one.
    const double az = enc * 2 * kPi / cfg_.encoder_per_rev;
    scan.azimuth_rad[a] = encoder_to_azimuth_rad(enc, cfg_.encoder_per_rev);
    const Eigen::Isometry3d T_w_r = gt.at(t) * T_base_radar;
    Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
    if (cfg_.doppler_shift)
      v_w = (gt.at(t + 0.01).translation() - gt.at(t - 0.01).translation()) / 0.02;
    std::fill(power.begin(), power.end(), 0.f);
    int lo = int(power.size()), hi = -1;
    for (const Ray& ray : rays_) {
      // Radar frame is z-down (FoMo): "up" elevation is -z.
      const double th = az + ray.az_offset;
      const Eigen::Vector3d d_r(std::cos(ray.elev) * std::cos(th),
                                std::cos(ray.elev) * std::sin(th), -std::sin(ray.elev));
      const Eigen::Vector3d d = T_w_r.linear() * d_r;
      world_.cast(T_w_r.translation(), d, cfg_.simulated_range_m, hits);
      double transmitted = 1.0;
      for (const RayHit& h : hits) {
        const MaterialProps mp = material_props(h.material);
        const double cos_inc = std::max(0.05, std::abs(h.normal.dot(d)));
        double p = cfg_.power_scale * mp.reflectivity * ray.weight * cos_inc * transmitted /
                   std::pow(std::max(h.range_m, 1.0), cfg_.range_exponent);
        if (cfg_.speckle) p *= speckle(rng);
        transmitted *= mp.transmission;
        double r = h.range_m;
        if (cfg_.doppler_shift) r += cfg_.doppler_beta_s * (-v_w.dot(d));
        auto deposit = [&](double range, double pw) {
          const int centre = int(std::lround(range / cfg_.bin_m)) + cfg_.sidelobe_bins;
          if (centre - cfg_.sidelobe_bins < 0 || centre + cfg_.sidelobe_bins >= int(power.size()))
            return;
          for (int k = -cfg_.sidelobe_bins; k <= cfg_.sidelobe_bins; ++k)
            power[centre + k] += float(pw) * kernel_[k + cfg_.sidelobe_bins];
          lo = std::min(lo, centre - cfg_.sidelobe_bins);
          hi = std::max(hi, centre + cfg_.sidelobe_bins);
        };
        if (h.terrain) {
          // Distributed ground clutter over the lit range interval, speckled per bin.
          const double tan_g =
              std::max(1e-3, cos_inc / std::sqrt(std::max(1e-9, 1 - cos_inc * cos_inc)));
          const double extent =
              std::min(cfg_.ground_extent_max_m, h.range_m * elevation_step_rad_ / tan_g);
          const int b0 = int(std::lround((r - 0.5 * extent) / cfg_.bin_m)) + cfg_.sidelobe_bins;
          const int b1 = int(std::lround((r + 0.5 * extent) / cfg_.bin_m)) + cfg_.sidelobe_bins;
          const double pc = p * clutter;
          for (int b = std::max(0, b0); b <= std::min(int(power.size()) - 1, b1); ++b) {
            const double rb = (b - cfg_.sidelobe_bins) * cfg_.bin_m;
            const double fall = std::pow(std::max(r, 1.0) / std::max(rb, 1.0), cfg_.range_exponent);
            const Eigen::Vector3d q = T_w_r.translation() + d * rb;
            const float tex = world_.terrain.texture(q.x(), q.y());
            power[b] += float(pc * fall * tex *
                              (cfg_.speckle ? 0.5f + 0.5f * speckle_bank_[(sp++) & 0xFFFF] : 1.0f));
          }
          lo = std::min(lo, std::max(0, b0));
          hi = std::max(hi, std::min(int(power.size()) - 1, b1));
        } else {
          deposit(r, p);
          if (cfg_.multipath_ghost && p > 1e4) deposit(2 * r, p * ghost);
        }
      }
    }
    std::uint8_t* row = scan.row(a);
    const std::size_t off = std::size_t(U(rng) * (kNoiseBank - cfg_.bins - 1));
    const float* noise = &noise_bank_[off];
    const float nstd = float(cfg_.noise_std_counts);
    for (int b = 0; b < cfg_.bins; ++b) {
      double v = floor_[b] + nstd * noise[b];
      const int pb = b + cfg_.sidelobe_bins;
      if (pb >= lo && pb <= hi && pb < int(power.size()) && power[pb] > 1e-3f) {
        double sig = to_counts * std::log10(1.0 + power[pb]);
        const double total = v + sig, knee = cfg_.compression_knee_counts;
        if (total > knee)
          sig = knee +
                cfg_.compression_headroom_counts *
                    std::tanh((total - knee) / cfg_.compression_headroom_counts) -
                v;
        v += sig;
      }
      row[b] = std::uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  scan.t_us = scan.azimuth_t_us[0];
  return scan;
}

}  // namespace tiro::sim
