// Submaps: 2-D voxelised point sets, each anchored at the 6-DoF radar pose where it was
// started. Lookup by tilt proximity (the paper's contribution) or plain nearest.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "tiro/core/icp2d.hpp"
#include "tiro/core/voxel_grid.hpp"

namespace tiro {

struct SubmapConfig {
  /// Search radius and the distance at which a new submap starts, metres. Default 20 (Table I).
  double r_submap_m = 20.0;
  /// Largest tilt difference (angle between the radar plane normals, i.e. the roll/pitch part
  /// of q_r) for a submap to be used or extended, degrees. Default 3 (Table I).
  double theta_tilt_deg = 3.0;
  /// true: closest submap among those within r_submap AND theta_tilt (paper). false: closest
  /// within r_submap whatever its tilt (ablation `tiro-nearest-submap`).
  bool tilt_proximity = true;
  /// Memory bound: when exceeded, the submap farthest from the current position is dropped.
  int max_submaps = 64;
  /// Search radius of the fallback lookup (NoSubmapPolicy::kNearestWithTiltFilter), metres.
  /// The scan that first leaves r_submap of the current submap has, by construction, no submap
  /// within r_submap yet (its own starts at insert); without a wider fallback it would lose one
  /// sweep of motion every r_submap metres (a 2 % scale error at 1.6 m/s, 6 % at 5 m/s).
  /// Default 40 (2 r_submap, well inside the 100 m sensing range); must be >= r_submap_m.
  double fallback_radius_m = 40.0;
  /// true: keep registering against the submap of the previous scan while it stays within
  /// r_submap and theta_tilt, instead of switching to whichever compatible anchor is closest.
  /// Each submap's frame carries the pose error of the scan that started it, so switching
  /// between overlapping submaps every scan (on rough ground, where tilt-proximity creates
  /// several at one place) makes the pose jump by their misalignment. Not in the paper
  /// (false = closest every scan, its literal reading). Default true.
  bool sticky = true;
  /// With the fallback, when the nearest submap's tilt differs from the scan's by more than
  /// theta_tilt: take only the heading from that registration and the translation from the
  /// prior (constant velocity, plus the accelerometer with imu.velocity_gain < 1). Why: where
  /// the tilt changes fast (a ramp's crest or foot) every k-strongest point is a terrain
  /// intersection that moves with the vehicle, and the registration stalls. Default false:
  /// on 21 sessions it halved tiro's quarry (KITTI 2-D median 1.76 -> 0.86 %) but lost the
  /// independent quarry winter (1.00 -> 1.17 %), where the velocity it carries already comes
  /// from stalled scans (docs/benchmark.md, session 10). Since the yaw prior's default is 0.02
  /// deg per sweep (session 25) the heading those scans give counts more, and the option no
  /// longer helps over tiro's crest (test FallbackPriorTranslation: 0.70 m without, 0.89 m with).
  /// With young_submap_scans as well and the paper's velocity prior, the two carry one velocity
  /// from scan to scan over the crest (3.43 m against 0.87 m; session 26).
  bool fallback_prior_translation = false;
  /// EXPERIMENTAL, off by default. A registration against a submap holding at most this many
  /// scans (one just started) takes the tighter translation prior young_submap_prior_sigma_m
  /// instead of registration.prior_sigma_m (with registration.prior_term; the heading is still
  /// registered). Why: against one scan the registration is scan-to-scan, and most new submaps
  /// start where the tilt has passed theta_tilt (a ramp's foot or crest, a rut), where the
  /// terrain returns move with the vehicle and one scan has few fixed targets to outvote them.
  /// The translation registered against tilt-started one-scan submaps was 8.7 % short on tiro's
  /// quarry winter s3 and 10.5 % on the independent quarry winter s1 (the prior, carried by the
  /// accelerometer: 0.6 and 2.2 %); in the independent ditch s2 the prior was the worse one
  /// (+9.0 % against +2.7 %). With 1, over 36 sessions of both worlds the KITTI 2-D median
  /// improves on every kind but the ditch (0.62 -> 0.73 %), 24 of 36 sessions (docs/benchmark.md,
  /// sessions 26 and 27). Not applied while the gyro bias is unknown, over an IMU gap, while the
  /// attitude recovers from one, and while the registrations disagree with the prior
  /// (young_submap_check_s). Why it is off: the reliability runs' relative bounds fail. Their
  /// clean run gains (1.35 -> 0.74 %) and the runs with a gap at the ramp's foot or a moving start
  /// do not (0.35 -> 1.71 %, 1.76 -> 1.76 %). The gap's outcome turns on the one registration
  /// after the tilt reset, and it flips between about 0.35 and 2 % when the gap moves by 0.1 s,
  /// with the option on or off. The gyro-prior and radar-only baselines were not measured with
  /// it (it is tiro's, not theirs). Default 0; 1 = on.
  int young_submap_scans = 0;
  /// Translation prior sigma of those registrations, m per scan. Default 0.015, the tightest of
  /// 0.015 / 0.03 / 0.05 tried on the 36 sessions, which gained the most on the quarries
  /// (session 26); 0.005-0.1 are sensible.
  double young_submap_prior_sigma_m = 0.015;
  /// The prior is leaned on only while the registrations against grown submaps agree with it:
  /// the running mean, with this time constant, of their registered minus predicted position
  /// over the interval (a velocity) lies within young_submap_max_prior_error_m_s. s; default 1
  /// (4 sweeps at FoMo's 4 Hz), 0.5-4 sensible; 0 turns the check off. Why: after an IMU gap the
  /// velocity can run off for many seconds (the test YoungSubmaps.AreNotLeanedOn...: 4.50 m
  /// displacement error with the check, 6.04 m without). The 10 s exclusion after each gap that
  /// it replaces lost on the reliability run's gap at 40 s (1.66 % against 0.93 %).
  double young_submap_check_s = 1.0;
  /// That bound, m/s. Default 0.4: a velocity that ran off after a gap misses by 0.7-1.4 m/s,
  /// steady driving 0.02-0.06 m/s (median; 90th percentile 0.06-0.3). 0.2 kept the ditch's
  /// median (0.64 %) but lost half the quarries' gain (36 sessions, docs/benchmark.md session 27).
  double young_submap_max_prior_error_m_s = 0.4;
};

struct Submap {
  int id = 0;
  Eigen::Isometry3d T_world_anchor = Eigen::Isometry3d::Identity();  ///< radar pose at creation
  VoxelGrid2D grid;
  int scans = 0;
  std::unique_ptr<PointIndex2D> index;  ///< rebuilt lazily after a merge
  const PointIndex2D& search_index();
};

class SubmapStore {
 public:
  SubmapStore(SubmapConfig cfg, double voxel_m) : cfg_(cfg), voxel_m_(voxel_m) {}
  /// The submap to register against for a scan predicted at T_world_radar, or nullptr: the
  /// closest within r_submap (and theta_tilt when tilt_proximity is on).
  /// With `sticky`, submap `current_id` (the previous scan's) wins while it is compatible.
  Submap* lookup(const Eigen::Isometry3d& T_world_radar, int current_id = -1);
  /// The fallback of NoSubmapPolicy::kNearestWithTiltFilter: the closest submap within
  /// fallback_radius_m, whatever its tilt, or nullptr.
  Submap* lookup_fallback(const Eigen::Isometry3d& T_world_radar);
  /// The submap within fallback_radius_m whose tilt is closest to the pose's, or nullptr.
  Submap* lookup_nearest_tilt(const Eigen::Isometry3d& T_world_radar);
  /// Merges points (radar frame at T_world_radar) into `matched` when the pose is still within
  /// r_submap and theta_tilt of its anchor; otherwise starts a new submap there.
  /// Returns the id of the submap that received the scan.
  int insert(Submap* matched, const Eigen::Isometry3d& T_world_radar,
             const std::vector<Eigen::Vector3d>& points_radar);
  std::size_t size() const { return submaps_.size(); }
  /// Marks the store as it is now, so that what is inserted after may be undone (the scans over
  /// an IMU gap, levelled with a bridged attitude): later inserts keep a copy of each older
  /// submap they first extend. A checkpoint already open is kept.
  void begin_checkpoint();
  bool checkpoint_open() const { return checkpoint_first_id_ >= 0; }
  /// Undoes every insert since the checkpoint (submaps started since are dropped, extended ones
  /// restored), but only if an older submap lies within fallback_radius_m of T_world_radar to
  /// register against; returns whether it did. The checkpoint is closed either way.
  bool roll_back(const Eigen::Isometry3d& T_world_radar);
  /// Closes the checkpoint, keeping what was inserted.
  void end_checkpoint();
  const SubmapConfig& config() const { return cfg_; }

 private:
  /// Anchor within radius_m of the pose and (if check_tilt) within theta_tilt of its tilt.
  bool compatible(const Submap& s, const Eigen::Isometry3d& T_world_radar, double radius_m,
                  bool check_tilt) const;
  /// Among the compatible ones, the nearest anchor, or with by_tilt the nearest tilt.
  Submap* closest(const Eigen::Isometry3d& T_world_radar, double radius_m, bool check_tilt,
                  bool by_tilt = false);
  /// A submap from before the open checkpoint (every submap, with none open).
  bool before_checkpoint(const Submap& s) const {
    return checkpoint_first_id_ < 0 || s.id < checkpoint_first_id_;
  }
  SubmapConfig cfg_;
  double voxel_m_;
  int next_id_ = 0;
  std::vector<std::unique_ptr<Submap>> submaps_;
  /// The open checkpoint: the first id started after it (-1: none), and the older submaps
  /// extended since, as they were.
  int checkpoint_first_id_ = -1;
  struct Saved {
    int id;
    VoxelGrid2D grid;
    int scans;
  };
  std::vector<Saved> saved_;
};

}  // namespace tiro
