// Runs an odometry method over a sequence source and writes the run folder:
// trajectory.tum, trajectory.kitti, diagnostics.csv, config.yaml, summary.json.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "tiro/core/odometry.hpp"
#include "tiro/eval/metrics.hpp"
#include "tiro/io/fomo_source.hpp"
#include "tiro/io/sequence_source.hpp"

namespace tiro::cli {

struct RunSummary {
  std::string method, sequence;
  int scans = 0, registration_failures = 0, no_submap = 0;
  int skipped_scans = 0;  ///< unreadable, repeated or out-of-order scans left out (not --strict)
  double median_ms_per_scan = 0, p99_ms_per_scan = 0, decode_ms_median = 0, peak_rss_mb = 0;
  double wall_ms_per_scan = 0;  ///< end to end: decoding, estimation and output, per scan fed
  int threads = 1;
  /// rms of the heading innovation (what the registration alone says against the gyro's turn)
  /// over the innovation_scans registered to a submap; 0 for methods without an IMU. It grows
  /// with a wrong imu.time_offset_ms (tiro imu-offset minimises it) or a bad gyro.
  double rms_heading_innovation_deg = 0;
  int innovation_scans = 0;
  /// ImuClockCheck over the run: about 0 with synchronised clocks, > 0 when the IMU's stamps are
  /// late; a warning is added from +-0.15 over 200 scans.
  double imu_clock_correlation = 0;
  int imu_clock_pairs = 0;
  std::optional<eval::EvalResult> eval3d, eval2d;
  std::string error;  ///< set when the run stopped (bad input, or a fault naming the scan)
  std::vector<std::string> warnings;
};

struct RunOptions {
  std::string method = "tiro";
  std::string config_path;  ///< optional YAML on top of the method preset
  /// Name the run goes by in summary.json (a bench variant's); empty: the method's.
  std::string label;
  bool progress = true;
  bool print_config = true;
  /// Threads for a run: 1 decodes and estimates one after the other; N > 1 decodes up to
  /// kDecodeAhead scans ahead on N - 1 threads while the estimator works, in order, so the
  /// trajectory is bit-identical to N = 1.
  int threads = 2;
  /// true: stop at the first unreadable or out-of-order scan (the trajectory so far is kept).
  /// false: skip it with a warning and go on; summary.json counts skipped_scans.
  bool strict = false;
};

/// All method names: tiro, its ablations, gyro-prior, cfear, orora.
std::vector<std::string> all_method_names();

/// true for the methods that read the IMU (tiro, its ablations, gyro-prior). On a source without
/// one, MethodRun runs radar-only instead and records a warning.
bool needs_imu(const std::string& method);

/// Loads and validates opt.config_path against opt.method's configuration (unknown keys, ranges)
/// without building the method. Throws ConfigError naming the file and what is wrong.
void check_method_config(const RunOptions& opt);

/// Builds the method (preset + YAML + extrinsics from the source's calibration) and writes
/// its effective configuration to *config_yaml. Throws ConfigError for unknown methods/keys.
std::unique_ptr<OdometryMethod> make_method(const RunOptions& opt, const io::SequenceSource& src,
                                            std::string* config_yaml);
/// The same with the extrinsics given directly (the Python module's Odometry).
std::unique_ptr<OdometryMethod> make_method(const RunOptions& opt, const io::FrameTree& calibration,
                                            std::string* config_yaml);

/// One method's run over a sequence, fed scan by scan, so that several methods can share one
/// (simulated) stream. Writes the run folder as it goes; finish() scores it and writes
/// summary.json (and aligned.csv when ground truth exists).
class MethodRun {
 public:
  /// Builds the method and opens the outputs. Throws ConfigError for a bad config.
  MethodRun(const io::SequenceSource& src, const RunOptions& opt, const std::string& out_dir);
  ~MethodRun();
  MethodRun(const MethodRun&) = delete;
  MethodRun& operator=(const MethodRun&) = delete;
  /// Feeds the IMU samples up to the end of this sweep, then the scan; returns its ms.
  double feed(const PolarScan& scan, const std::vector<ImuSample>& imu, double decode_ms);
  /// Records that the sequence stopped on bad input (the trajectory so far is kept).
  void stop(const std::string& error);
  /// Records a scan left out of the run, with the reason (a warning in the summary).
  void skip(const std::string& reason);
  void set_timing(double wall_ms_per_scan, int threads);
  RunSummary finish(const io::SequenceSource& src);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Never throws for bad data inside the sequence: the error is recorded in the summary (and the
/// trajectory so far is on disk). Throws for a config problem before the run starts.
RunSummary run_pipeline(const io::SequenceSource& src, const RunOptions& opt,
                        const std::string& out_dir);

/// The evaluation used by run/bench: kabsch alignment (FoMo) in 3-D, and the 2-D variant.
eval::EvalResult evaluate_run(const Trajectory& gt, const Trajectory& est, bool planar);

std::string format_summary(const RunSummary& s);

}  // namespace tiro::cli
