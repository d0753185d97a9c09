#include "pipeline.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "imu_offset.hpp"
#include "progress.hpp"
#include "report_json.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/io/trajectory_io.hpp"

namespace tiro::cli {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = std::size_t(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

constexpr std::size_t kMaxSkipWarnings = 10;

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;
}

/// The methods stamp a pose at its sweep's first azimuth, which is what FoMo names a scan by.
/// A dataset that names scans by another azimuth (Boreas: the middle one) is scored, and its
/// benchmark evaluated, at that stamp: the pose is moved there along the motion from the
/// previous pose (constant velocity, the deskew's own assumption). FoMo runs are untouched.
StampedPose at_scan_stamp(const StampedPose& pose, const PolarScan& scan,
                          const std::optional<StampedPose>& previous) {
  if (scan.azimuth_t_us.empty() || scan.t_us == scan.azimuth_t_us.front()) return pose;
  const double stamp_s = scan.t_us * 1e-6;
  StampedPose out = pose;
  out.t_s = stamp_s;
  if (!previous || pose.t_s <= previous->t_s) return out;
  const double f = (stamp_s - pose.t_s) / (pose.t_s - previous->t_s);
  const Eigen::Isometry3d delta = previous->T_world_body.inverse() * pose.T_world_body;
  const Eigen::AngleAxisd rot(delta.rotation());
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = Eigen::AngleAxisd(rot.angle() * f, rot.axis()).toRotationMatrix();
  step.translation() = delta.translation() * f;
  out.T_world_body = pose.T_world_body * step;
  return out;
}

}  // namespace

std::vector<std::string> all_method_names() {
  auto names = io::odometry_method_names();
  names.push_back("cfear");
  names.push_back("orora");
  return names;
}

bool needs_imu(const std::string& method) {
  const auto names = io::odometry_method_names();
  return method != "radar-only" && std::find(names.begin(), names.end(), method) != names.end();
}

void check_method_config(const RunOptions& opt) {
  if (opt.method == "orora") {
    OroraConfig cfg;
    if (!opt.config_path.empty()) io::load_orora_config(opt.config_path, cfg);
  } else if (opt.method == "cfear") {
    CfearConfig cfg;
    if (!opt.config_path.empty()) io::load_cfear_config(opt.config_path, cfg);
  } else {
    OdometryConfig cfg = io::odometry_preset(opt.method);
    if (!opt.config_path.empty()) io::load_odometry_config(opt.config_path, cfg);
    io::validate(cfg);
  }
}

std::unique_ptr<OdometryMethod> make_method(const RunOptions& opt, const io::SequenceSource& src,
                                            std::string* config_yaml) {
  return make_method(opt, src.calibration(), config_yaml);
}

std::unique_ptr<OdometryMethod> make_method(const RunOptions& opt, const io::FrameTree& calibration,
                                            std::string* config_yaml) {
  if (opt.method == "orora") {
    OroraConfig cfg;
    if (!opt.config_path.empty()) io::load_orora_config(opt.config_path, cfg);
    OdometryConfig tmp;
    io::set_extrinsics(tmp, calibration);
    cfg.T_base_radar = tmp.T_base_radar;
    *config_yaml = "# method: orora\n" + io::orora_config_yaml(cfg) + "\n";
    return std::make_unique<OroraOdometry>(cfg);
  }
  if (opt.method == "cfear") {
    CfearConfig cfg;
    if (!opt.config_path.empty()) io::load_cfear_config(opt.config_path, cfg);
    OdometryConfig tmp;
    io::set_extrinsics(tmp, calibration);
    cfg.T_base_radar = tmp.T_base_radar;
    *config_yaml = "# method: cfear\n" + io::cfear_config_yaml(cfg) + "\n";
    return std::make_unique<CfearOdometry>(cfg);
  }
  OdometryConfig cfg = io::odometry_preset(opt.method);
  if (!opt.config_path.empty()) io::load_odometry_config(opt.config_path, cfg);
  io::validate(cfg);
  io::set_extrinsics(cfg, calibration);
  *config_yaml = "# method: " + opt.method + "\n" + io::odometry_config_yaml(cfg) + "\n";
  return std::make_unique<Odometry>(cfg);
}

eval::EvalResult evaluate_run(const Trajectory& gt, const Trajectory& est, bool planar) {
  eval::EvalOptions o;
  o.alignment = eval::Alignment::kKabsch;
  o.planar = planar;
  return eval::evaluate(gt, est, o);
}

struct MethodRun::Impl {
  std::string out_dir;
  RunSummary sum;
  std::unique_ptr<OdometryMethod> method;
  io::TrajectoryWriter tum, kitti;
  std::FILE* diag = nullptr;
  Trajectory est;
  std::vector<double> proc_ms, decode_ms;
  ImuClockCheck clock_check;  ///< also the rms heading innovation
  std::size_t next_imu = 0;
  std::vector<std::string> skip_reasons;
  std::vector<std::string> notes;            ///< warnings from before the run (a method fallback)
  std::optional<StampedPose> last_raw_pose;  ///< the method's previous pose, as it stamped it
  struct Skipped {
    int scan;
    double after_t_s;
    std::string reason;
  };
  std::vector<Skipped> skipped;
  Impl(const std::string& dir)
      : out_dir(dir),
        tum((std::filesystem::path(dir) / "trajectory.tum").string(), io::TrajectoryFormat::kTum),
        kitti((std::filesystem::path(dir) / "trajectory.kitti").string(),
              io::TrajectoryFormat::kKitti) {}
};

MethodRun::MethodRun(const io::SequenceSource& src, const RunOptions& requested,
                     const std::string& out_dir) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  RunOptions opt = requested;
  std::string fallback;
  if (!src.has_imu() && needs_imu(opt.method)) {
    // A radar-only dataset (Boreas, Oxford): the IMU methods would wait for IMU data forever.
    fallback = src.name() + " has no IMU: method " + opt.method + " fell back to radar-only";
    opt.method = "radar-only";
    std::fprintf(stderr, "tiro: %s\n", fallback.c_str());
  }
  std::string cfg_yaml;
  auto method = make_method(opt, src, &cfg_yaml);  // throws ConfigError before any output
  impl_ = std::make_unique<Impl>(out_dir);
  impl_->method = std::move(method);
  if (!fallback.empty()) impl_->notes.push_back(fallback);
  std::ofstream(fs::path(out_dir) / "config.yaml") << cfg_yaml;
  if (opt.print_config)
    std::fprintf(stderr, "effective configuration (%s):\n%s", opt.method.c_str(), cfg_yaml.c_str());
  impl_->sum.method = opt.label.empty() ? opt.method : opt.label;
  impl_->sum.sequence = src.name();
  const fs::path diag_path = fs::path(out_dir) / "diagnostics.csv";
  impl_->diag = std::fopen(diag_path.c_str(), "w");
  if (!impl_->diag) throw io::InputError(diag_path.string(), "cannot open for writing");
  std::fprintf(
      impl_->diag,
      "scan,t_s,status,features,after_tilt_filter,source_voxels,submap_points,icp_iterations,"
      "icp_correspondences,icp_rmse_m,matched_submap,inserted_submap,submaps,ms_decode,ms_features,"
      "ms_deskew,ms_lookup,ms_filter,ms_icp,ms_update,ms_total,heading_correction_deg,"
      "heading_innovation_deg,yaw_bias_rad_s,tilt_transition,along_track_accel_m_s2,tilt_aid_"
      "deg,prior_error_m_s,young_submap_prior,gyro_heading_rate_deg_s\n");
}

MethodRun::~MethodRun() {
  if (impl_ && impl_->diag) std::fclose(impl_->diag);
}

double MethodRun::feed(const PolarScan& scan, const std::vector<ImuSample>& imu, double decode_ms) {
  Impl& m = *impl_;
  OdometryMethod& odom = *m.method;
  const std::size_t imu_end = imu_feed_end(imu, m.next_imu, scan, odom.imu_time_offset_us());
  while (m.next_imu < imu_end) odom.add_imu(imu[m.next_imu++]);
  const ScanResult r = odom.add_scan(scan);
  const auto& d = r.diag;
  const StampedPose pose = at_scan_stamp(r.pose, scan, m.last_raw_pose);
  m.last_raw_pose = r.pose;
  m.tum.write(pose);
  m.kitti.write(pose);
  m.est.push_back(pose);
  if (d.status != ScanStatus::kImuNotReady) {
    m.proc_ms.push_back(d.ms_total);
    m.decode_ms.push_back(decode_ms);
  }
  m.sum.registration_failures += d.status == ScanStatus::kRegistrationFailed;
  m.sum.no_submap += d.status == ScanStatus::kNoSubmap;
  m.clock_check.add(d.status == ScanStatus::kRegistered, d.gyro_heading_rate_deg_s,
                    d.heading_innovation_deg);
  std::fprintf(
      m.diag,
      "%d,%.6f,%s,%d,%d,%d,%d,%d,%d,%.4f,%d,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.5f,"
      "%.5f,%.3e,%d,%.4f,%.4f,%.4f,%d,%.4f\n",
      m.sum.scans, pose.t_s, to_string(d.status), d.features, d.after_tilt_filter, d.source_voxels,
      d.submap_points, d.icp_iterations, d.icp_correspondences, d.icp_rmse_m, d.matched_submap,
      d.inserted_submap, d.submaps, decode_ms, d.ms_features, d.ms_deskew, d.ms_lookup, d.ms_filter,
      d.ms_icp, d.ms_update, d.ms_total, d.heading_correction_deg, d.heading_innovation_deg,
      d.yaw_bias_rad_s, int(d.tilt_transition), d.along_track_accel_m_s2, d.tilt_aid_deg,
      d.prior_error_m_s, int(d.young_submap_prior), d.gyro_heading_rate_deg_s);
  ++m.sum.scans;
  return d.ms_total;
}

void MethodRun::stop(const std::string& error) { impl_->sum.error = error; }

void MethodRun::skip(const std::string& reason) {
  impl_->skipped.push_back({impl_->sum.scans + impl_->sum.skipped_scans,
                            impl_->est.empty() ? NAN : impl_->est.back().t_s, reason});
  ++impl_->sum.skipped_scans;
  // Keep the summary readable on a badly broken session: the first few reasons, then a count.
  if (impl_->skip_reasons.size() < kMaxSkipWarnings) impl_->skip_reasons.push_back(reason);
}

void MethodRun::set_timing(double wall_ms_per_scan, int threads) {
  impl_->sum.wall_ms_per_scan = wall_ms_per_scan;
  impl_->sum.threads = threads;
}

RunSummary MethodRun::finish(const io::SequenceSource& src) {
  namespace fs = std::filesystem;
  Impl& m = *impl_;
  RunSummary& sum = m.sum;
  std::fclose(m.diag);
  m.diag = nullptr;
  sum.warnings = m.notes;
  for (const auto& w : m.method->warnings()) sum.warnings.push_back(w);
  for (const auto& r : m.skip_reasons) sum.warnings.push_back("skipped scan: " + r);
  if (sum.skipped_scans > int(m.skip_reasons.size()))
    sum.warnings.push_back(std::to_string(sum.skipped_scans - int(m.skip_reasons.size())) +
                           " more scans skipped");
  sum.imu_clock_correlation = m.clock_check.correlation();
  sum.imu_clock_pairs = m.clock_check.pairs();
  if (const auto w = m.clock_check.warning()) sum.warnings.push_back(*w);
  sum.median_ms_per_scan = percentile(m.proc_ms, 0.5);
  sum.rms_heading_innovation_deg = m.clock_check.rms_innovation_deg();
  sum.innovation_scans = m.clock_check.registered_scans();
  sum.p99_ms_per_scan = percentile(m.proc_ms, 0.99);
  sum.decode_ms_median = percentile(m.decode_ms, 0.5);
  sum.peak_rss_mb = peak_rss_mb();
  std::optional<Trajectory> gt_used;
  if (!m.est.empty()) {
    std::optional<Trajectory> gt;
    try {
      gt = src.ground_truth();
    } catch (const io::InputError& e) {
      sum.warnings.push_back(std::string("ground truth not used: ") + e.what());
    }
    if (gt) {
      try {
        sum.eval3d = evaluate_run(*gt, m.est, false);
        sum.eval2d = evaluate_run(*gt, m.est, true);
        gt_used = std::move(gt);
      } catch (const std::invalid_argument& e) {
        sum.warnings.push_back(std::string("evaluation failed: ") + e.what());
      }
    }
  }
  const std::string& out_dir = m.out_dir;
  if (sum.eval2d) {
    // Aligned (as scored: 3-D, kabsch), associated positions for the report's figures, with the
    // roll and pitch of both (the estimate's own, unaligned, gravity-levelled attitude; the
    // ground truth's only when it has orientations, NaN otherwise).
    std::ofstream f(fs::path(out_dir) / "aligned.csv");
    f << "t_s,gt_x,gt_y,gt_z,est_x,est_y,est_z,error_m,est_roll_deg,est_pitch_deg,gt_roll_deg,"
         "gt_pitch_deg\n";
    const auto& e = *sum.eval3d;
    const auto nearest = [](const Trajectory& traj, double t) -> const StampedPose& {
      auto it = std::lower_bound(traj.begin(), traj.end(), t,
                                 [](const StampedPose& p, double v) { return p.t_s < v; });
      if (it == traj.end()) return traj.back();
      if (it != traj.begin() && t - std::prev(it)->t_s < it->t_s - t) --it;
      return *it;
    };
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    for (std::size_t k = 0; k < e.t_s.size(); ++k) {
      const Eigen::Vector3d est_rpy =
          roll_pitch_yaw(nearest(m.est, e.t_s[k]).T_world_body.linear());
      Eigen::Vector3d gt_rpy = Eigen::Vector3d::Constant(NAN);
      if (e.ref_has_orientation)
        gt_rpy = roll_pitch_yaw(nearest(*gt_used, e.t_s[k]).T_world_body.linear());
      f << std::fixed << e.t_s[k] << "," << e.ref_positions[k].x() << "," << e.ref_positions[k].y()
        << "," << e.ref_positions[k].z() << "," << e.est_positions[k].x() << ","
        << e.est_positions[k].y() << "," << e.est_positions[k].z() << ","
        << (e.est_positions[k] - e.ref_positions[k]).norm() << "," << est_rpy.x() * kDeg << ","
        << est_rpy.y() * kDeg << "," << gt_rpy.x() * kDeg << "," << gt_rpy.y() * kDeg << "\n";
    }
  }
  {
    // Scans left out of the run, placed after the last pose before them (for the track figure).
    std::ofstream f(fs::path(out_dir) / "skipped.csv");
    f << "scan,after_t_s,reason\n";
    for (const auto& sk : m.skipped) {
      std::string reason = sk.reason;
      std::replace(reason.begin(), reason.end(), ',', ';');
      std::replace(reason.begin(), reason.end(), '\n', ' ');
      f << sk.scan << "," << std::fixed << sk.after_t_s << "," << reason << "\n";
    }
  }
  nlohmann::json j;
  j["method"] = sum.method;
  j["sequence"] = sum.sequence;
  j["scans"] = sum.scans;
  j["registration_failures"] = sum.registration_failures;
  j["skipped_scans"] = sum.skipped_scans;
  j["wall_ms_per_scan"] = sum.wall_ms_per_scan;
  j["threads"] = sum.threads;
  j["no_submap_scans"] = sum.no_submap;
  j["median_ms_per_scan"] = sum.median_ms_per_scan;
  j["p99_ms_per_scan"] = sum.p99_ms_per_scan;
  j["decode_ms_median"] = sum.decode_ms_median;
  j["peak_rss_mb"] = sum.peak_rss_mb;
  j["rms_heading_innovation_deg"] = sum.rms_heading_innovation_deg;
  j["innovation_scans"] = sum.innovation_scans;
  j["imu_clock_correlation"] = sum.imu_clock_correlation;
  j["imu_clock_pairs"] = sum.imu_clock_pairs;
  j["warnings"] = sum.warnings;
  if (!sum.error.empty()) j["error"] = sum.error;
  if (sum.eval3d) {
    j["rte100_pct"] = number_or_null(sum.eval3d->rte100_pct);
    j["ape_rmse_m"] = number_or_null(sum.eval3d->ape_rmse_m);
    j["final_error_m"] = number_or_null(sum.eval3d->final_error_m);
    j["alignment_tilt_deg"] = number_or_null(sum.eval3d->alignment_tilt_deg);
    j["kitti_t_err_pct"] = number_or_null(sum.eval3d->kitti.t_err_pct);
    j["kitti_r_err_deg_per_100m"] = number_or_null(sum.eval3d->kitti.r_err_deg_per_100m);
    j["eval_3d"] = eval_to_json(*sum.eval3d, {});
  }
  if (sum.eval2d) {
    j["rte100_2d_pct"] = number_or_null(sum.eval2d->rte100_pct);
    j["ape_rmse_2d_m"] = number_or_null(sum.eval2d->ape_rmse_m);
    eval::EvalOptions o2;
    o2.planar = true;
    j["eval_2d"] = eval_to_json(*sum.eval2d, o2);
  }
  std::ofstream(fs::path(out_dir) / "summary.json") << j.dump(2) << "\n";
  return sum;
}

namespace {

/// One scan as the decoder hands it over: the scan, or why it could not be read.
struct DecodedScan {
  std::optional<PolarScan> scan;
  std::string error;         ///< why the scan could not be read (scan is empty)
  bool input_error = false;  ///< error is a bad file (InputError), not a program fault
  double decode_ms = 0;
};

DecodedScan decode_scan(const io::SequenceSource& src, std::size_t i) {
  DecodedScan item;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    item.scan = src.scan(i);
  } catch (const io::InputError& e) {
    item.error = e.what();
    item.input_error = true;
  } catch (const std::exception& e) {
    item.error = "scan " + std::to_string(i) + ": " + e.what();
  }
  item.decode_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return item;
}

/// Scans decoded ahead of the estimator, in order, with at most `ahead` waiting. Each decoder
/// thread takes the next index; the consumer takes index 0, 1, 2, ... whatever order they
/// finish in. A scan that fails to decode is handed over as its error, in its place.
class DecodeAhead {
 public:
  DecodeAhead(const io::SequenceSource& src, int decoders, std::size_t ahead)
      : src_(src), ahead_(ahead) {
    for (int k = 0; k < decoders; ++k) threads_.emplace_back([this] { work(); });
  }
  ~DecodeAhead() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    for (auto& t : threads_) t.join();
  }
  DecodedScan take(std::size_t i) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return ready_.count(i) > 0; });
    DecodedScan item = std::move(ready_.at(i));
    ready_.erase(i);
    consumed_ = i + 1;
    changed_.notify_all();
    return item;
  }

 private:
  void work() {
    for (;;) {
      std::size_t i = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stopping_ || next_ < consumed_ + ahead_; });
        if (stopping_ || next_ >= src_.num_scans()) return;
        i = next_++;
      }
      DecodedScan item = decode_scan(src_, i);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ready_[i] = std::move(item);
      }
      changed_.notify_all();
    }
  }

 private:
  const io::SequenceSource& src_;
  const std::size_t ahead_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::size_t, DecodedScan> ready_;
  std::size_t next_ = 0, consumed_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

constexpr std::size_t kDecodeAhead = 4;

}  // namespace

RunSummary run_pipeline(const io::SequenceSource& src, const RunOptions& opt,
                        const std::string& out_dir) {
  MethodRun run(src, opt, out_dir);
  const auto wall0 = std::chrono::steady_clock::now();
  int fed = 0;
  try {
    const std::vector<ImuSample> imu = src.imu();
    ProgressBar bar(opt.method + " " + src.name(), src.num_scans(), opt.progress);
    std::optional<DecodeAhead> ahead;
    if (opt.threads > 1) ahead.emplace(src, opt.threads - 1, kDecodeAhead);
    std::optional<std::int64_t> last_t_us;
    for (std::size_t i = 0; i < src.num_scans(); ++i) {
      DecodedScan item = ahead ? ahead->take(i) : decode_scan(src, i);
      if (item.scan && last_t_us && item.scan->t_us <= *last_t_us) {
        // A frozen or replayed radar: the output must never repeat or go back in time.
        item.error = "scan " + std::to_string(i) + " stamped " + std::to_string(item.scan->t_us) +
                     " us is not after the previous scan (" + std::to_string(*last_t_us) +
                     " us): repeated or out of order";
        item.input_error = true;
        item.scan.reset();
      }
      if (!item.scan) {
        if (!item.input_error || opt.strict) {
          run.stop(item.error);
          break;
        }
        run.skip(item.error);
        bar.update(i + 1, "skipped");
        continue;
      }
      last_t_us = item.scan->t_us;
      double ms = 0;
      try {
        ms = run.feed(*item.scan, imu, item.decode_ms);
      } catch (const std::exception& e) {
        // A fault inside the estimator: stop, but keep what was done and say where.
        run.stop("scan " + std::to_string(i) + " (t " + std::to_string(item.scan->t_us) +
                 " us): " + e.what());
        break;
      }
      ++fed;
      char extra[64];
      std::snprintf(extra, sizeof extra, "%.1f ms/scan", ms);
      bar.update(i + 1, extra);
    }
  } catch (const std::exception& e) {
    run.stop(e.what());
  }
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  run.set_timing(fed > 0 ? wall_ms / fed : 0.0, std::max(1, opt.threads));
  return run.finish(src);
}

std::string format_summary(const RunSummary& s) {
  char buf[1024];
  std::string out;
  std::snprintf(
      buf, sizeof buf,
      "%s on %s: %d scans, %d registration failures, %d without a submap\n"
      "  processing %.2f ms/scan median (p99 %.2f), decode %.2f ms median, wall %.2f ms/scan "
      "(%d threads), peak RSS %.0f MB\n",
      s.method.c_str(), s.sequence.c_str(), s.scans, s.registration_failures, s.no_submap,
      s.median_ms_per_scan, s.p99_ms_per_scan, s.decode_ms_median, s.wall_ms_per_scan, s.threads,
      s.peak_rss_mb);
  out += buf;
  if (s.skipped_scans > 0)
    out += "  " + std::to_string(s.skipped_scans) + " scans skipped (see the warnings)\n";
  if (s.eval3d) {
    std::snprintf(buf, sizeof buf,
                  "  RTE(100 m) %.2f %% (2-D %.2f %%), APE %.2f m, final error %.2f m, KITTI t_err "
                  "%.2f %% over %.0f m\n",
                  s.eval3d->rte100_pct, s.eval2d ? s.eval2d->rte100_pct : NAN, s.eval3d->ape_rmse_m,
                  s.eval3d->final_error_m, s.eval3d->kitti.t_err_pct, s.eval3d->ref_path_length_m);
    out += buf;
  }
  for (const auto& w : s.warnings) out += "  warning: " + w + "\n";
  if (!s.error.empty()) out += "  STOPPED: " + s.error + "\n";
  return out;
}

}  // namespace tiro::cli
