#include "imu_offset.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "pipeline.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/odometry_config.hpp"

namespace tiro::cli {
namespace {

// The scans of a source up to a given time after its first one.
class FirstSeconds : public io::SequenceSource {
 public:
  FirstSeconds(const io::SequenceSource& src, double seconds) : src_(src), n_(src.num_scans()) {
    if (seconds <= 0 || n_ < 2) return;
    const std::int64_t end_us = src.scan(0).t_us + static_cast<std::int64_t>(seconds * 1e6);
    std::size_t lo = 0, hi = n_;  // scan stamps increase: bisect on them
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (src.scan(mid).t_us <= end_us ? lo : hi) = mid;
    }
    n_ = lo + 1;
  }
  std::string name() const override { return src_.name(); }
  std::size_t num_scans() const override { return n_; }
  PolarScan scan(std::size_t i) const override { return src_.scan(i); }
  std::vector<ImuSample> imu() const override { return src_.imu(); }
  bool has_imu() const override { return src_.has_imu(); }
  io::FrameTree calibration() const override { return src_.calibration(); }
  std::optional<Trajectory> ground_truth() const override { return src_.ground_truth(); }

 private:
  const io::SequenceSource& src_;
  std::size_t n_;
};

}  // namespace

void ImuClockCheck::add(bool registered, double rate_deg_s, double innovation_deg) {
  if (!registered) {
    have_previous_ = false;
    return;
  }
  ++registered_;
  innovation_sq_sum_deg2_ += innovation_deg * innovation_deg;
  if (have_previous_) {
    const double x = rate_deg_s - previous_rate_, y = innovation_deg;
    ++n_;
    sx_ += x;
    sy_ += y;
    sxx_ += x * x;
    syy_ += y * y;
    sxy_ += x * y;
  }
  previous_rate_ = rate_deg_s;
  have_previous_ = true;
}

double ImuClockCheck::rms_innovation_deg() const {
  return registered_ > 0 ? std::sqrt(innovation_sq_sum_deg2_ / registered_) : 0.0;
}

double ImuClockCheck::correlation() const {
  if (n_ < 3) return 0;
  const double vx = sxx_ - sx_ * sx_ / n_, vy = syy_ - sy_ * sy_ / n_;
  const double cxy = sxy_ - sx_ * sy_ / n_;
  return vx > 0 && vy > 0 ? cxy / std::sqrt(vx * vy) : 0.0;
}

std::optional<std::string> ImuClockCheck::warning() const {
  const double r = correlation();
  if (n_ < kMinPairs || std::abs(r) < kWarnCorrelation) return std::nullopt;
  char text[320];
  std::snprintf(text, sizeof text,
                "the heading innovations follow the gyro's changes of turn rate (correlation "
                "%+.2f over %d scans): the IMU's clock looks %s against the radar's; `tiro "
                "imu-offset` estimates imu.time_offset_ms",
                r, n_, r > 0 ? "late" : "early");
  return std::string(text);
}

const ImuOffsetTrial& lowest_cost(const std::vector<ImuOffsetTrial>& trials) {
  return *std::min_element(trials.begin(), trials.end(), [](const auto& a, const auto& b) {
    return a.rms_innovation_deg < b.rms_innovation_deg;
  });
}

ImuOffsetResult fit_offset_minimum(std::vector<ImuOffsetTrial> trials, double step_ms) {
  ImuOffsetResult r;
  std::sort(trials.begin(), trials.end(),
            [](const auto& a, const auto& b) { return a.offset_ms < b.offset_ms; });
  r.trials = trials;
  if (trials.size() < 3) {
    r.failure = "fewer than 3 trial offsets";
    return r;
  }
  const ImuOffsetTrial* best = &lowest_cost(trials);
  if (best == &trials.front() || best == &trials.back()) {
    r.failure = "the smallest heading innovation is at the end of the searched offsets";
    r.offset_ms = best->offset_ms;
    return r;
  }
  // The mean squared innovation grows with the square of the offset's error: fit
  // c0 + c1 x + c2 x^2 to the trials within one coarse step of the best.
  std::vector<const ImuOffsetTrial*> near;
  for (const auto& t : trials)
    if (std::abs(t.offset_ms - best->offset_ms) <= step_ms + 1e-9) near.push_back(&t);
  if (near.size() < 3) {
    r.failure = "fewer than 3 trials within one step of the best";
    r.offset_ms = best->offset_ms;
    return r;
  }
  Eigen::MatrixXd A(near.size(), 3);
  Eigen::VectorXd y(near.size());
  for (std::size_t i = 0; i < near.size(); ++i) {
    const double x = (near[i]->offset_ms - best->offset_ms) / step_ms;
    A.row(i) << 1.0, x, x * x;
    y(i) = near[i]->rms_innovation_deg * near[i]->rms_innovation_deg;
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(y);
  if (!(c(2) > 0)) {
    r.failure = "the heading innovation does not rise around its smallest value";
    r.offset_ms = best->offset_ms;
    return r;
  }
  const double vertex = std::clamp(-c(1) / (2 * c(2)), -1.0, 1.0);
  r.offset_ms = best->offset_ms + vertex * step_ms;
  const double at_min = c(0) + c(1) * vertex + c(2) * vertex * vertex;
  const double one_step = at_min + c(2);  // the parabola one coarse step from its vertex
  r.rise_pct = 100.0 * (std::sqrt(one_step / std::max(at_min, 1e-30)) - 1.0);
  r.ok = true;
  return r;
}

ImuOffsetResult search_offset(const std::function<ImuOffsetTrial(double)>& run_trial,
                              const ImuOffsetOptions& opt) {
  std::vector<ImuOffsetTrial> trials;
  const auto trial = [&](double offset_ms) {
    for (const auto& t : trials)
      if (std::abs(t.offset_ms - offset_ms) < 1e-6) return;
    trials.push_back(run_trial(offset_ms));
  };
  const int steps = static_cast<int>(std::floor(opt.max_offset_ms / opt.step_ms + 1e-9));
  if (opt.full_grid) {
    for (int i = -steps; i <= steps; ++i) trial(i * opt.step_ms);
  } else {
    // Downhill a coarse step at a time from 0 and one step either side, while the smallest
    // innovation is at an end of the trials and the range allows another step.
    trial(0);
    for (int lo = -std::min(steps, 1), hi = std::min(steps, 1);;) {
      trial(lo * opt.step_ms);
      trial(hi * opt.step_ms);
      const double at = lowest_cost(trials).offset_ms;
      if (std::abs(at - hi * opt.step_ms) < 1e-6 && hi < steps)
        ++hi;
      else if (std::abs(at - lo * opt.step_ms) < 1e-6 && lo > -steps)
        --lo;
      else
        break;
    }
  }
  // Refine at half the step on either side of the coarse minimum.
  const double centre = lowest_cost(trials).offset_ms;
  if (std::abs(centre) < opt.max_offset_ms - 1e-9) {
    trial(centre - 0.5 * opt.step_ms);
    trial(centre + 0.5 * opt.step_ms);
  }
  return fit_offset_minimum(trials, opt.step_ms);
}

ImuOffsetResult estimate_imu_offset(const io::SequenceSource& src, const ImuOffsetOptions& opt,
                                    const std::string& out_dir) {
  if (!src.has_imu()) throw io::InputError(src.name(), "no IMU log, so no IMU time offset");
  OdometryConfig base = io::odometry_preset("tiro");
  if (!opt.config_path.empty()) io::load_odometry_config(opt.config_path, base);
  const FirstSeconds part(src, opt.seconds);
  std::filesystem::create_directories(out_dir);
  const auto trial = [&](double offset_ms) {
    OdometryConfig c = base;
    c.imu.time_offset_ms = offset_ms;
    char name[64];
    std::snprintf(name, sizeof name, "trial_%+.1fms", offset_ms);
    const std::string dir = out_dir + "/" + name;
    std::filesystem::create_directories(dir);
    RunOptions ro;
    ro.config_path = dir + "/trial.yaml";
    std::ofstream(ro.config_path) << io::odometry_config_yaml(c);
    ro.progress = ro.print_config = false;
    const RunSummary s = run_pipeline(part, ro, dir);
    if (!s.error.empty())
      throw io::InputError(src.name(), "trial at " + std::string(name) + ": " + s.error);
    // The scans registered to a submap at their own tilt: the fallback and the scans with no
    // submap measure something else.
    return ImuOffsetTrial{offset_ms, s.rms_heading_innovation_deg, s.innovation_scans};
  };
  return search_offset(trial, opt);
}

}  // namespace tiro::cli
