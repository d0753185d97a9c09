// The IMU-radar time offset of a recording (`tiro imu-offset`). tiro is run over the first
// seconds of the recording with imu.time_offset_ms set to trial offsets; the offset at
// which the gyro's heading changes agree best with the registrations' (the smallest rms heading
// innovation, what the pairs alone say against the IMU's prediction) is the estimate. A wrong
// offset shows where the yaw rate changes, at a turn's entry and exit, where the gyro's interval
// then covers another part of the turn than the radar's sweep.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tiro/io/sequence_source.hpp"

namespace tiro::cli {

struct ImuOffsetOptions {
  double seconds = 120;        ///< of the recording to use (0 = all); it must hold some turns
  double max_offset_ms = 200;  ///< the search stays within +- this
  double step_ms = 50;         ///< coarse step; the minimum is then refined at half of it
  /// Every coarse step in +-max_offset_ms (11 runs at the defaults) instead of walking downhill
  /// from 0 (5 runs for an offset within 25 ms of 0, one more per further step): for a cost
  /// with more than one dip.
  bool full_grid = false;
  std::string config_path;  ///< odometry YAML on top of tiro's defaults (optional)
};

struct ImuOffsetTrial {
  double offset_ms = 0;
  double rms_innovation_deg = 0;  ///< over the registered scans
  int scans = 0;
};

struct ImuOffsetResult {
  bool ok = false;
  std::string failure;   ///< why not ok
  double offset_ms = 0;  ///< for imu.time_offset_ms
  double rise_pct = 0;   ///< how much the cost rises one coarse step either side
  std::vector<ImuOffsetTrial> trials;
};

/// A check of the IMU's clock within one run, with no trial runs. With the IMU's stamps late by
/// tau, the gyro's heading change over a scan interval is off by about tau x the change of the
/// heading rate across it, so the heading innovations follow the changes of the gyro's heading
/// rate from one registered scan to the next. Their correlation is about zero with synchronised
/// clocks (-0.03..+0.06 on five sessions of both worlds, -0.11 on a short descent) and
/// +0.09..+0.50 with the IMU 50 ms late (docs/benchmark.md, session 30). The slope is not the
/// offset: the yaw prior and the innovation's scaling take most of it (a fifth to a sixth
/// shows), hence `tiro imu-offset`.
class ImuClockCheck {
 public:
  /// |correlation| from which warning() speaks: 2 standard errors (1 / sqrt(n)) of a null
  /// correlation at kMinPairs scans, 4 at 700 (3 minutes); the synchronised runs measured stayed
  /// within 0.06, but for a 90 s descent (-0.11).
  static constexpr double kWarnCorrelation = 0.15;
  static constexpr int kMinPairs = 200;

  /// One scan: whether it was registered to a submap at its own tilt, the gyro's heading rate
  /// since the scan before and the heading innovation.
  void add(bool registered, double gyro_heading_rate_deg_s, double heading_innovation_deg);
  int pairs() const { return n_; }
  /// The scans registered to a submap at their own tilt, and the rms of their heading
  /// innovation (every one, not only the pairs): the cost `tiro imu-offset` minimises.
  int registered_scans() const { return registered_; }
  double rms_innovation_deg() const;
  /// Pearson correlation of the innovation with the rate's change over consecutive registered
  /// scans; 0 with fewer than 3 pairs or no change of rate.
  double correlation() const;
  /// A sentence for the run's warnings when the correlation says late or early.
  std::optional<std::string> warning() const;

 private:
  bool have_previous_ = false;
  double previous_rate_ = 0;
  int n_ = 0, registered_ = 0;
  double innovation_sq_sum_deg2_ = 0;
  double sx_ = 0, sy_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0;
};

/// The trial with the smallest rms heading innovation (the first of equals); `trials` must not
/// be empty.
const ImuOffsetTrial& lowest_cost(const std::vector<ImuOffsetTrial>& trials);

/// Vertex of the parabola fitted (least squares) to the squared costs of the trials nearest the
/// smallest one; `rise_pct` is set from them. Needs 3 trials with distinct offsets.
ImuOffsetResult fit_offset_minimum(std::vector<ImuOffsetTrial> trials, double step_ms);

/// The trial offsets and the fit: `run_trial(offset_ms)` gives the rms heading innovation at an
/// offset. Walks downhill from 0 in coarse steps (or tries the whole grid, opt.full_grid), then
/// half a step either side of the best, and fits the minimum (fit_offset_minimum).
ImuOffsetResult search_offset(const std::function<ImuOffsetTrial(double)>& run_trial,
                              const ImuOffsetOptions& opt);

/// Runs the trials (each a tiro run into out_dir/trial_<offset>) and fits the minimum. Throws
/// InputError when the source has no IMU, ConfigError for a bad config.
ImuOffsetResult estimate_imu_offset(const io::SequenceSource& src, const ImuOffsetOptions& opt,
                                    const std::string& out_dir);

}  // namespace tiro::cli
