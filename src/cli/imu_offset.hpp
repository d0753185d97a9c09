// The IMU-radar time offset of a recording (`tiro imu-offset`). tiro is run over the first
// seconds of the recording with imu.time_offset_ms set to a grid of trial offsets; the offset at
// which the gyro's heading changes agree best with the registrations' (the smallest rms heading
// innovation, what the pairs alone say against the IMU's prediction) is the estimate. A wrong
// offset shows where the yaw rate changes, at a turn's entry and exit, where the gyro's interval
// then covers another part of the turn than the radar's sweep.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tiro/io/sequence_source.hpp"

namespace tiro::cli {

struct ImuOffsetOptions {
  double seconds = 120;        ///< of the recording to use (0 = all); it must hold some turns
  double max_offset_ms = 200;  ///< the coarse grid spans +- this
  double step_ms = 50;         ///< coarse step; the minimum is then refined at half of it
  std::string config_path;     ///< odometry YAML on top of tiro's defaults (optional)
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

/// Vertex of the parabola fitted (least squares) to the squared costs of the trials nearest the
/// smallest one; `rise_pct` is set from them. Needs 3 trials with distinct offsets.
ImuOffsetResult fit_offset_minimum(std::vector<ImuOffsetTrial> trials, double step_ms);

/// Runs the trials (each a tiro run into out_dir/trial_<offset>) and fits the minimum. Throws
/// InputError when the source has no IMU, ConfigError for a bad config.
ImuOffsetResult estimate_imu_offset(const io::SequenceSource& src, const ImuOffsetOptions& opt,
                                    const std::string& out_dir);

}  // namespace tiro::cli
