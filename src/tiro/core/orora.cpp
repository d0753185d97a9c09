#include "tiro/core/orora.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "tiro/core/geometry.hpp"

namespace tiro {
namespace {

double angle_of(const Eigen::Isometry2d& T) {
  return std::atan2(T.linear()(1, 0), T.linear()(0, 0));
}

}  // namespace

Image8 polar_to_cartesian(const PolarScan& scan, double res_m, double half_width_m,
                          int min_intensity) {
  Image8 im;
  const int n = 2 * int(std::lround(half_width_m / res_m)) + 1;
  im.width = im.height = n;
  im.pixels.assign(std::size_t(n) * n, 0);
  const int rows = int(scan.num_azimuths());
  if (rows == 0 || scan.num_bins == 0) return im;
  const double two_pi = 2 * std::numbers::pi, step = two_pi / rows;
  const double az0 = scan.azimuth_rad.empty() ? 0.0 : scan.azimuth_rad[0];
  const double c = 0.5 * (n - 1);
  for (int v = 0; v < n; ++v)
    for (int u = 0; u < n; ++u) {
      const double x = (u - c) * res_m, y = (v - c) * res_m;
      const double r = std::hypot(x, y);
      if (r > half_width_m) continue;
      double az = std::atan2(y, x) - az0;
      az -= two_pi * std::floor(az / two_pi);
      // Nearest azimuth row (linear interpolation between rows smears point returns and made
      // the simulated red runs worse), max over the range bins the pixel spans, so that point
      // returns survive the down-sampling.
      const int row = int(std::lround(az / step)) % rows;
      const int b0 = std::max(
          0, int(std::floor((r - 0.5 * res_m - scan.range_offset_m) / scan.range_resolution_m)));
      const int b1 = std::min(
          scan.num_bins - 1,
          int(std::ceil((r + 0.5 * res_m - scan.range_offset_m) / scan.range_resolution_m)));
      const std::uint8_t* data = scan.row(std::size_t(row));
      int best = 0;
      for (int b = b0; b <= b1; ++b) best = std::max(best, int(data[b]));
      im.pixels[std::size_t(v) * n + u] = std::uint8_t(best > min_intensity ? best : 0);
    }
  return im;
}

ScanResult OroraOdometry::add_scan(const PolarScan& scan) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  ScanResult out;
  auto& d = out.diag;
  const std::int64_t t0 = scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.front();
  const Image8 image =
      polar_to_cartesian(scan, cfg_.cart_resolution_m, cfg_.cart_range_m, cfg_.min_intensity);
  std::vector<OrbFeature> features = detect_orb(image, cfg_.orb);
  d.features = int(features.size());
  d.ms_features = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  const double c = 0.5 * (image.width - 1);
  auto metric = [&](const OrbFeature& f) {
    return Eigen::Vector2d((f.x - c) * cfg_.cart_resolution_m, (f.y - c) * cfg_.cart_resolution_m);
  };
  Eigen::Isometry2d motion = last_motion_;  // constant-velocity prediction
  if (!have_prev_) {
    d.status = ScanStatus::kNoSubmap;
  } else {
    const auto t_icp = Clock::now();
    const auto matches = match_orb(features, prev_features_, cfg_.match_ratio, cfg_.max_hamming);
    std::vector<Eigen::Vector2d> src, tgt;
    for (const auto& m : matches) {
      src.push_back(metric(features[std::size_t(m.query)]));
      tgt.push_back(metric(prev_features_[std::size_t(m.train)]));
    }
    d.source_voxels = int(matches.size());
    d.submap_points = int(prev_features_.size());
    const RobustRigid2DResult r = estimate_rigid_2d_robust(src, tgt, cfg_.robust);
    d.icp_correspondences = int(r.inliers.size());
    d.icp_iterations = r.gnc_iterations;
    const Eigen::Isometry2d corr = last_motion_.inverse() * r.T_target_source;
    if (!r.success || int(r.inliers.size()) < cfg_.min_inliers) {
      d.status = ScanStatus::kRegistrationFailed;
      d.failure = "too few consistent matches (" + std::to_string(r.inliers.size()) + ")";
    } else if (corr.translation().norm() > cfg_.max_correction_m ||
               std::abs(angle_of(corr)) > deg2rad(cfg_.max_correction_deg)) {
      d.status = ScanStatus::kRegistrationFailed;
      d.failure = "diverged: motion far from the constant-velocity prediction";
    } else {
      motion = r.T_target_source;
      double sse = 0;
      for (int i : r.inliers)
        sse += (tgt[std::size_t(i)] - motion * src[std::size_t(i)]).squaredNorm();
      d.icp_rmse_m = std::sqrt(sse / double(r.inliers.size()));
    }
    d.ms_icp = std::chrono::duration<double, std::milli>(Clock::now() - t_icp).count();
    pose_ = pose_ * motion;
    last_motion_ = motion;
  }
  prev_features_ = std::move(features);
  have_prev_ = true;
  Eigen::Isometry3d T_r0_r = Eigen::Isometry3d::Identity();
  T_r0_r.linear() = rot_z(angle_of(pose_));
  T_r0_r.translation() << pose_.translation(), 0.0;
  out.pose = {t0 * 1e-6, cfg_.T_base_radar * T_r0_r * cfg_.T_base_radar.inverse()};
  d.ms_total = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return out;
}

}  // namespace tiro
