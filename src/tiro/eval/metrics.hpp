// Trajectory evaluation: FoMo's RTE (evo-style consecutive RPE on positions), the KITTI odometry
// metric, APE, timestamp association, FoMo's time-offset estimation and the alignment modes of
// fomo-sdk. Works with position-only ground truth (FoMo's gt.txt).
#pragma once

#include <string>
#include <vector>

#include "tiro/core/types.hpp"

namespace tiro::eval {

enum class Alignment {
  kNone,    ///< use the trajectories as they are
  kKabsch,  ///< both moved to start at the origin; rotation from the first 25 % of positions
  kStart,   ///< Umeyama SE(3), no scale, on the first 1000 positions
  kFull,    ///< Umeyama SE(3), no scale, on all positions
};
Alignment parse_alignment(const std::string& name);
std::string to_string(Alignment a);

struct EvalOptions {
  Alignment alignment = Alignment::kKabsch;
  double max_time_diff_s = 0.05;      ///< association tolerance (fomo-sdk: 0.05 s)
  bool estimate_time_offset = false;  ///< fomo-sdk's speed cross-correlation step
  bool associate_by_index = false;    ///< KITTI files carry no stamps
  bool planar = false;                ///< 2-D: drop z, keep only yaw (radar odometry is 2-D)
  std::vector<double> rte_deltas_m = {100, 200, 300, 400, 500, 600, 700, 800};
  std::vector<double> kitti_lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  int kitti_step_frames = 10;  ///< devkit: a new first frame every 10 frames
};

struct Association {
  std::vector<int> ref_index, est_index;
};
/// evo's rule: for each stamp of the SHORTER trajectory, the nearest stamp of the longer one
/// (first on ties), kept if |dt| <= max_diff. est stamps are shifted by est_offset_s first.
Association associate(const std::vector<double>& ref_t_s, const std::vector<double>& est_t_s,
                      double max_diff_s, double est_offset_s = 0.0);

/// fomo-sdk's time-offset step on associated stamps/positions; returns the shift in seconds to
/// add to the estimate's stamps (assumes 10 Hz, as fomo-sdk does).
double estimate_time_offset_s(const std::vector<double>& ref_t,
                              const std::vector<Eigen::Vector3d>& ref_p,
                              const std::vector<double>& est_t,
                              const std::vector<Eigen::Vector3d>& est_p);

struct RteResult {
  double delta_m = 0;
  int segments = 0;
  double rmse_m = 0;
  double rte_pct = 0;  ///< 100 * rmse / delta; NaN when there is no segment
};

struct KittiLength {
  double length_m = 0;
  int segments = 0;
  double t_err_pct = 0;
  double r_err_deg_per_100m = 0;
};

struct KittiResult {
  int segments = 0;
  double t_err_pct = 0;           ///< mean over all segments, NaN if none
  double r_err_deg_per_100m = 0;  ///< NaN when the ground truth has no orientation
  std::vector<KittiLength> per_length;
};

struct EvalResult {
  int n_associated = 0;
  double time_shift_s = 0;
  double ape_rmse_m = 0;
  double final_error_m = 0;
  /// How far the alignment turned the estimate's up axis, deg (0 for none and in 2-D). Kabsch on
  /// a nearly straight first quarter is poorly determined about that line: a large value with a
  /// small height error before alignment means the 3-D score measures the alignment.
  double alignment_tilt_deg = 0;
  double ref_path_length_m = 0;
  bool ref_has_orientation = false;
  std::vector<RteResult> rte;
  double rte100_pct = 0;  ///< RTE at the first delta (100 m by default)
  KittiResult kitti;
  // Aligned, associated trajectories (for figures and per-segment diagnostics).
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> ref_positions, est_positions;
};

/// Throws std::invalid_argument when the trajectories cannot be associated at all.
EvalResult evaluate(const Trajectory& reference, const Trajectory& estimate,
                    const EvalOptions& options);

/// Evo RPE pairs (all_pairs = False): the path length on `positions` accumulates from index 0;
/// each time it reaches delta an id is kept and the accumulator restarts; pairs are consecutive
/// ids.
std::vector<std::pair<int, int>> consecutive_pairs_by_path(
    const std::vector<Eigen::Vector3d>& positions, double delta_m);

/// KITTI devkit metric on index-associated poses.
KittiResult kitti_metric(const std::vector<Eigen::Isometry3d>& ref,
                         const std::vector<Eigen::Isometry3d>& est,
                         const std::vector<double>& lengths_m, int step_frames,
                         bool rotation_valid);

}  // namespace tiro::eval
