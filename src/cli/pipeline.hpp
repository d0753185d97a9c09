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
  double median_ms_per_scan = 0, p99_ms_per_scan = 0, decode_ms_median = 0, peak_rss_mb = 0;
  std::optional<eval::EvalResult> eval3d, eval2d;
  std::string error;  ///< set when the run stopped on bad input
  std::vector<std::string> warnings;
};

struct RunOptions {
  std::string method = "tiro";
  std::string config_path;  ///< optional YAML on top of the method preset
  bool progress = true;
  bool print_config = true;
};

/// All method names: tiro, its ablations, gyro-prior, cfear (and orora, not implemented).
std::vector<std::string> all_method_names();

/// Builds the method (preset + YAML + extrinsics from the source's calibration) and writes
/// its effective configuration to *config_yaml. Throws ConfigError for unknown methods/keys.
std::unique_ptr<OdometryMethod> make_method(const RunOptions& opt, const io::SequenceSource& src,
                                            std::string* config_yaml);

/// Never throws for bad data inside the sequence: the error is recorded in the summary (and the
/// trajectory so far is on disk). Throws for a config problem before the run starts.
RunSummary run_pipeline(const io::SequenceSource& src, const RunOptions& opt,
                        const std::string& out_dir);

/// The evaluation used by run/bench: kabsch alignment (FoMo) in 3-D, and the 2-D variant.
eval::EvalResult evaluate_run(const Trajectory& gt, const Trajectory& est, bool planar);

std::string format_summary(const RunSummary& s);

}  // namespace tiro::cli
