// Weighted point-to-point ICP in 2-D (x, y, yaw) with k_nn correspondences per point and a
// robust kernel, solved in closed form each iteration.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace tiro {

enum class RobustKernel { kNone, kHuber, kCauchy };

/// IRLS weight of a residual r (metres) under the kernel with scale c.
double robust_weight(RobustKernel kernel, double r, double c);

struct IcpConfig {
  /// Voxel size for both clouds, metres. Default 1.0 (Table I); 0.25..3.
  double voxel_m = 1.0;
  /// Nearest neighbours per source point. Default 4 (Table I); 1..10.
  int knn = 4;
  /// Pairs farther apart are ignored, metres. Default 2.0: about twice the voxel size, so a
  /// good prior converges and a wrong one cannot pull in far clutter.
  double max_correspondence_m = 2.0;
  /// Robust kernel on the pair distance. Default Cauchy (the paper does not say; libpointmatcher
  /// offers it and it matches the tilt filter's weighting), scale 0.25 m (a quarter voxel).
  /// Why not wider: with k_nn = 4 every source point also pulls toward neighbouring voxels a
  /// metre away, and where the map is denser on one side (speckled ground and snow clutter,
  /// densest where the vehicle has already been) that pull is biased backwards: in the
  /// simulated winter forest 0.5 m made every 100 m come out 1.2 % short, 0.25 m 0.8 %
  /// (orange winter seeds 7 and 13; red unchanged). 0.05..5.
  RobustKernel kernel = RobustKernel::kCauchy;
  double kernel_scale_m = 0.25;
  /// The prior (constant velocity + IMU yaw change) as a Gaussian term of the least squares,
  /// next to the pairs: the estimate is the MAP of "pairs with noise point_sigma_m" and "prior
  /// with noise prior_sigma_m / prior_sigma_yaw_deg". false uses the prior only as the initial
  /// guess (the paper's reading). Where the geometry constrains a direction well the data wins;
  /// where it does not (corridors, ditches, open snow, a scan at a very different tilt that the
  /// tilt filter has thinned to a few near points) the result stays near the prior instead of
  /// sliding. Implemented exactly in the closed-form solver as four virtual pairs around the
  /// scan centroid, at distance prior_sigma_m / prior_sigma_yaw from it.
  bool prior_term = true;
  /// Noise of one correspondence, metres. Default 0.5 (half a voxel); 0.05..5. Only the
  /// ratios to the prior sigmas matter.
  double point_sigma_m = 0.5;
  /// Per-scan error of the constant-velocity translation prior, metres. Default 0.1: a ground
  /// vehicle changing speed by 2 m/s^2 drifts 6 cm from constant velocity in 0.25 s; slip adds
  /// to that. 0.01..10 (10 = practically no translation prior).
  double prior_sigma_m = 0.1;
  /// Per-scan error of the IMU yaw-change prior, degrees. Default 0.02. The gyro's white noise
  /// alone would say 0.002-0.005 (the VN-100's angle random walk, 6.2e-5 rad/s/sqrt(Hz) in
  /// fixtures/fomo/kalibr-vectornav.yaml, is 0.0018 deg over a 0.25 s sweep; measured on the
  /// independent world: 0.002-0.006 deg per scan), and 0.005 was the default until session 25.
  /// But a gyro's larger errors are not white: a scale-factor error (0.1-0.3 % in the
  /// independent world) has the sign of the turn on every scan, and the bias wanders (1.3e-6
  /// rad/s^2/sqrt(Hz): about 1.8 deg over the 17 min of a 2 km orange run). Held at 0.005 the
  /// registration could not take them out: on the independent quarries the heading gained
  /// exactly the generator's scale error (0.22 % of the turns), at 0.02 0.10 %. Over both
  /// worlds, 31 sessions and the paper protocol, 0.01 / 0.02 / 0.05 were run (docs/benchmark.md,
  /// session 25): 0.02 was better than 0.005 on Red (0.49 -> 0.44 %), Orange (1.46 -> 1.23 %)
  /// and both independent quarries (KITTI 2-D 0.69 -> 0.59, 0.70 -> 0.63 %), even on the ditch
  /// (0.61), while 0.05 let each scan's registration set the heading and every new submap freeze
  /// its yaw error in (why 96a47a9 had tightened it from 0.05 to 0.005). With the
  /// registration's own yaw noise of about 0.02 deg per scan this is a complementary filter
  /// whose time constant is a few scans. Scale it with the gyro (the MTi-30 in FoMo is ~9x
  /// noisier). 0.001..10.
  double prior_sigma_yaw_deg = 0.02;
  /// Keep each source point's k nearest target points between iterations while the point has
  /// moved less than half the gap to its (k+1)-th neighbour, which proves they are still the
  /// k nearest (see NeighbourCache in icp2d.cpp). The result is the same as with false (a new
  /// KD-tree search every iteration); only the time differs. false is there to check that.
  bool reuse_correspondences = true;
  /// Iteration cap and convergence thresholds on the per-iteration update.
  int max_iterations = 40;
  double converged_translation_m = 1e-4;
  double converged_rotation_rad = 1e-5;
  /// Divergence checks: fewer pairs than this, or a correction from the prior larger than these
  /// bounds, marks the registration failed (the caller falls back to the prior). The prior is
  /// constant velocity + IMU rotation: in 0.25 s a ground vehicle (< 4 m/s^2, the IMU tracking
  /// rotation to a fraction of a degree) deviates from it by centimetres, so a metre or five
  /// degrees of correction means the registration locked onto the wrong structure.
  int min_correspondences = 25;
  double max_correction_m = 1.0;
  double max_correction_deg = 5.0;
};

/// KD-tree over 2-D target points (nanoflann).
class PointIndex2D {
 public:
  explicit PointIndex2D(std::vector<Eigen::Vector2d> points);
  ~PointIndex2D();
  PointIndex2D(const PointIndex2D&) = delete;
  PointIndex2D& operator=(const PointIndex2D&) = delete;
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  /// Up to k nearest; returns the count found.
  std::size_t knn(const Eigen::Vector2d& q, std::size_t k, std::size_t* indices,
                  double* sq_dists) const;
  /// Indices of all points within radius_m of q (unsorted).
  void within(const Eigen::Vector2d& q, double radius_m, std::vector<std::size_t>& indices) const;

 private:
  struct Tree;
  std::vector<Eigen::Vector2d> points_;
  std::unique_ptr<Tree> tree_;
};

struct IcpResult {
  Eigen::Isometry2d T_target_source = Eigen::Isometry2d::Identity();
  bool success = false;
  bool converged = false;
  int iterations = 0;
  int correspondences = 0;
  double rmse_m = 0;  ///< weighted RMS pair distance at the last iteration
  /// Heading information (1/rad^2) of the pairs and of the prior at the last iteration: the
  /// pairs' share of the heading correction is data / (data + prior), so the correction divided
  /// by that share is what the pairs alone say (the heading innovation).
  double yaw_information_pairs = 0, yaw_information_prior = 0;
  std::string failure;  ///< empty on success
};

/// `prior` is the prediction the prior term and the divergence check refer to; by default the
/// initial guess. A refinement pass starts from an earlier result but keeps the prediction.
IcpResult register_icp_2d(const std::vector<Eigen::Vector2d>& source,
                          const std::vector<double>& source_weights, const PointIndex2D& target,
                          const Eigen::Isometry2d& initial_guess, const IcpConfig& cfg,
                          const Eigen::Isometry2d* prior = nullptr);

}  // namespace tiro
