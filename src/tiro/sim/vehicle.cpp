#include "tiro/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "tiro/core/geometry.hpp"

namespace tiro::sim {

Eigen::Isometry3d GroundTruth::at(double t) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (t_s.empty()) return T;
  const double f = std::clamp(t * rate_hz, 0.0, double(t_s.size() - 1));
  const std::size_t i = std::min(t_s.size() - 2, std::size_t(f));
  const double u = f - i;
  T.linear() = orientation[i].slerp(u, orientation[i + 1]).toRotationMatrix();
  T.translation() = (1 - u) * position[i] + u * position[i + 1];
  return T;
}

namespace {

std::vector<double> gaussian_smooth(const std::vector<double>& x, double sigma_samples) {
  if (sigma_samples < 0.5) return x;
  const int half = int(std::ceil(3 * sigma_samples));
  std::vector<double> k(2 * half + 1);
  double ks = 0;
  for (int i = -half; i <= half; ++i)
    ks += k[i + half] = std::exp(-0.5 * i * i / (sigma_samples * sigma_samples));
  std::vector<double> y(x.size());
  const long n = long(x.size());
  for (long i = 0; i < n; ++i) {
    double s = 0;
    for (int j = -half; j <= half; ++j) s += k[j + half] * x[std::clamp(i + j, 0L, n - 1)];
    y[i] = s / ks;
  }
  return y;
}

// Smooth zero-mean, unit-std process over n path samples: white noise filtered by a Gaussian of
// sigma samples, whose autocorrelation exp(-d^2 / (4 sigma^2)) falls to 1/e at 2 sigma.
std::vector<double> smooth_unit_noise(std::size_t n, double sigma_samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> white(n);
  for (auto& w : white) w = g(rng);
  std::vector<double> y = gaussian_smooth(white, sigma_samples);
  double mean = 0, var = 0;
  for (double v : y) mean += v / double(n);
  for (double v : y) var += (v - mean) * (v - mean) / double(n);
  const double inv_std = var > 0 ? 1.0 / std::sqrt(var) : 0.0;
  for (auto& v : y) v = (v - mean) * inv_std;
  return y;
}

}  // namespace

GroundTruth simulate_vehicle(const ScenarioConfig& c, const Path& path, const World& world,
                             double rate_hz) {
  const double ds = 0.25, L = path.length();
  const std::size_t n = path.s.size();
  // Speed limit along the path: top speed, lateral acceleration in turns, slow in the quarry.
  std::vector<double> vlim(n);
  // The driver's cruise factor scales the chosen speeds (open road and quarry); the lateral
  // acceleration limit in turns stays a hard limit.
  std::vector<double> cruise(n, 1.0);
  if (c.speed_variation_sigma > 0 && n > 1) {
    const auto noise = smooth_unit_noise(n, 0.5 * c.speed_variation_length_m / ds,
                                         c.seed * 0x9E3779B97F4A7C15ULL + 3);
    for (std::size_t i = 0; i < n; ++i) cruise[i] = std::exp(c.speed_variation_sigma * noise[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    double v = c.max_speed_m_s * cruise[i];
    if (c.quarry.enabled) {
      const double u = path.s[i] - c.quarry.start_s_m;
      const double qlen = 2 * c.quarry.approach_m + c.quarry.downhill_length_m +
                          c.quarry.floor_length_m + c.quarry.uphill_length_m;
      if (u > -10 && u < qlen) v = std::min(v, c.quarry_speed_m_s * cruise[i]);
    }
    const double k = std::abs(path.curvature[i]);
    if (k > 1e-6) v = std::min(v, std::sqrt(c.max_lateral_accel_m_s2 / k));
    vlim[i] = v;
  }
  // Braking feasibility (backward pass) and stop at the end.
  vlim.back() = 0;
  for (std::size_t i = n - 1; i-- > 0;)
    vlim[i] = std::min(vlim[i], std::sqrt(vlim[i + 1] * vlim[i + 1] + 2 * c.max_accel_m_s2 * ds));
  auto vlim_at = [&](double s) {
    return vlim[std::min(n - 1, std::size_t(std::max(0.0, s) / ds))];
  };

  GroundTruth gt;
  gt.rate_hz = rate_hz;
  const double dt = 1.0 / rate_hz;
  std::vector<double> xs, ys, yaws, speeds, lat_acc;
  double s = 0, v = 0, t = 0;
  bool done = false;
  int stop_samples = 0;
  while (!done) {
    if (t >= c.static_start_s && s < L) {
      const double target = vlim_at(s + v * 0.5);  // look ahead half a second
      v = std::clamp(target, v - c.max_accel_m_s2 * dt, v + c.max_accel_m_s2 * dt);
      v = std::max(v, 0.05);  // creep to the end of the path so the run always finishes
      s = std::min(L, s + v * dt);
    } else if (s >= L) {
      v = 0;
      if (++stop_samples > int(2 * rate_hz)) done = true;
    }
    const double fs = std::clamp(s / ds, 0.0, double(n - 1));
    const std::size_t i = std::min(n - 2, std::size_t(fs));
    const double u = fs - i;
    xs.push_back((1 - u) * path.x[i] + u * path.x[i + 1]);
    ys.push_back((1 - u) * path.y[i] + u * path.y[i + 1]);
    const double dh = std::remainder(path.heading[i + 1] - path.heading[i], 2 * std::numbers::pi);
    yaws.push_back(path.heading[i] + u * dh);
    speeds.push_back(v);
    lat_acc.push_back(v * v * path.curvature[i]);
    gt.t_s.push_back(t);
    t += dt;
  }
  const std::size_t m = xs.size();
  // Unwrap the track heading.
  for (std::size_t k = 1; k < m; ++k)
    yaws[k] = yaws[k - 1] + std::remainder(yaws[k] - yaws[k - 1], 2 * std::numbers::pi);

  // Slip: the body yaws away from the track with lateral acceleration and with the cross slope
  // (the vehicle crabs downhill), through a first-order lag (0.5 s).
  std::vector<double> body_yaw(m), roll(m), pitch(m), z(m);
  double beta = 0;
  const double lag = std::exp(-dt / 0.5);
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector3d nrm = world.terrain.normal(xs[k], ys[k]);
    const Eigen::Vector2d left(-std::sin(yaws[k]), std::cos(yaws[k]));
    const double cross =
        -(nrm.x() * left.x() + nrm.y() * left.y());  // >0: ground rises to the left
    const double moving = speeds[k] > 0.05 ? 1.0 : 0.0;
    const double beta_target = moving * (c.slip_turn_gain * lat_acc[k] - c.slip_slope_gain * cross);
    beta = lag * beta + (1 - lag) * beta_target;
    body_yaw[k] = yaws[k] + beta;
    // Wheel contacts: front/rear at +-wheelbase/2, left/right at +-track/2.
    const double cy = std::cos(body_yaw[k]), sy = std::sin(body_yaw[k]);
    auto h = [&](double fx, double fy) {
      const double x = xs[k] + fx * cy - fy * sy, y = ys[k] + fx * sy + fy * cy;
      return world.terrain.height(x, y);
    };
    const double a = c.wheelbase_m / 2, b = c.track_m / 2;
    const double fl = h(a, b), fr = h(a, -b), rl = h(-a, b), rr = h(-a, -b);
    pitch[k] = std::atan2(0.5 * (rl + rr) - 0.5 * (fl + fr), c.wheelbase_m);  // nose down positive
    roll[k] = std::atan2(0.5 * (fl + rl) - 0.5 * (fr + rr), c.track_m);  // left side up positive
    z[k] = 0.25 * (fl + fr + rl + rr);
  }
  const double sigma = c.attitude_smoothing_s * rate_hz;
  roll = gaussian_smooth(roll, sigma);
  pitch = gaussian_smooth(pitch, sigma);
  z = gaussian_smooth(z, sigma);
  body_yaw = gaussian_smooth(body_yaw, sigma);
  gt.position.resize(m);
  gt.orientation.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Matrix3d R = from_roll_pitch_yaw(roll[k], pitch[k], body_yaw[k]);
    gt.orientation[k] = Eigen::Quaterniond(R);
    if (k > 0 && gt.orientation[k].dot(gt.orientation[k - 1]) < 0) gt.orientation[k].coeffs() *= -1;
    gt.position[k] = Eigen::Vector3d(xs[k], ys[k], z[k]) + R.col(2) * c.base_height_m;
  }
  gt.speed_m_s = std::move(speeds);
  return gt;
}

}  // namespace tiro::sim
