#include "tiro/core/icp2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>

#include "tiro/core/geometry.hpp"

namespace tiro {

namespace {
struct CloudAdaptor {
  const std::vector<Eigen::Vector2d>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                        CloudAdaptor, 2, std::size_t>;

}  // namespace

double robust_weight(RobustKernel k, double r, double c) {
  const double a = std::abs(r);
  switch (k) {
    case RobustKernel::kNone:
      return 1.0;
    case RobustKernel::kHuber:
      return a <= c ? 1.0 : c / a;
    case RobustKernel::kCauchy:
      return 1.0 / (1.0 + (a / c) * (a / c));
  }
  return 1.0;
}

struct PointIndex2D::Tree {
  CloudAdaptor adaptor;
  KdTree index;
  explicit Tree(const std::vector<Eigen::Vector2d>& p)
      : adaptor{p}, index(2, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
};

PointIndex2D::PointIndex2D(std::vector<Eigen::Vector2d> points)
    : points_(std::move(points)), tree_(std::make_unique<Tree>(points_)) {}
PointIndex2D::~PointIndex2D() = default;

std::size_t PointIndex2D::knn(const Eigen::Vector2d& q, std::size_t k, std::size_t* idx,
                              double* d2) const {
  if (points_.empty()) return 0;
  return tree_->index.knnSearch(q.data(), k, idx, d2);
}

void PointIndex2D::within(const Eigen::Vector2d& q, double radius_m,
                          std::vector<std::size_t>& indices) const {
  indices.clear();
  if (points_.empty()) return;
  static thread_local std::vector<std::pair<std::size_t, double>> found;
  found.clear();
  nanoflann::SearchParams params;
  params.sorted = false;
  // nanoflann's L2 adaptor works in squared distances.
  tree_->index.radiusSearch(q.data(), radius_m * radius_m, found, params);
  for (const auto& f : found) indices.push_back(f.first);
}

namespace {
// The k nearest target points of each source point, kept between ICP iterations. Once the
// estimate settles, points move by micrometres per iteration and a new KD-tree search would
// return the same neighbours. The search asks for k + 1: if a point has moved by less than half
// the gap between its k-th and (k+1)-th neighbour since the search, no other target point can
// have come nearer than the k kept ones (triangle inequality), so the kept ones are the answer.
// Their distances are recomputed as nanoflann computes them and put in nanoflann's order, so
// the result equals a fresh search: the trajectory is unchanged, the searches are fewer.
class NeighbourCache {
 public:
  static constexpr int kMaxKnn = 16;
  NeighbourCache(const PointIndex2D& target, std::size_t k, std::size_t num_source, bool reuse)
      : target_(target), k_(k), reuse_(reuse), entries_(num_source) {}

  std::size_t find(std::size_t i, const Eigen::Vector2d& q, std::size_t* idx, double* d2) {
    Entry& e = entries_[i];
    if (reuse_ && e.valid && (q - e.query).norm() < e.margin_m) {
      for (std::size_t j = 0; j < e.count; ++j) {
        idx[j] = e.idx[j];
        d2[j] = squared_distance(q, target_.points()[e.idx[j]]);
      }
      // Insertion sort, stable like nanoflann's result set (ties keep the search's order).
      for (std::size_t j = 1; j < e.count; ++j)
        for (std::size_t m = j; m > 0 && d2[m - 1] > d2[m]; --m) {
          std::swap(d2[m - 1], d2[m]);
          std::swap(idx[m - 1], idx[m]);
        }
      return e.count;
    }
    std::size_t found_idx[kMaxKnn + 1];
    double found_d2[kMaxKnn + 1];
    const std::size_t found = target_.knn(q, k_ + 1, found_idx, found_d2);
    e.valid = true;
    e.query = q;
    e.count = std::min(found, k_);
    // Fewer than k + 1 target points: every point is a neighbour, whatever the motion.
    e.margin_m = found > k_ ? 0.5 * (std::sqrt(found_d2[k_]) - std::sqrt(found_d2[k_ - 1])) - 1e-9
                            : std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < e.count; ++j) {
      e.idx[j] = idx[j] = found_idx[j];
      d2[j] = found_d2[j];
    }
    return e.count;
  }

 private:
  // The same arithmetic as nanoflann's L2_Simple_Adaptor::evalMetric (difference target minus
  // query, summed over x then y), so a cached distance is bit-equal to a searched one.
  static double squared_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& p) {
    double result = 0;
    const double dx = p.x() - q.x();
    result += dx * dx;
    const double dy = p.y() - q.y();
    result += dy * dy;
    return result;
  }
  struct Entry {
    bool valid = false;
    Eigen::Vector2d query = Eigen::Vector2d::Zero();
    double margin_m = 0;
    std::size_t count = 0;
    std::size_t idx[kMaxKnn];
  };
  const PointIndex2D& target_;
  std::size_t k_;
  bool reuse_;
  std::vector<Entry> entries_;
};

}  // namespace

IcpResult register_icp_2d(const std::vector<Eigen::Vector2d>& source,
                          const std::vector<double>& w_src, const PointIndex2D& target,
                          const Eigen::Isometry2d& start, const IcpConfig& cfg,
                          const Eigen::Isometry2d* prior) {
  IcpResult res;
  const Eigen::Isometry2d initial = prior ? *prior : start;
  res.T_target_source = start;
  const int k = std::clamp(cfg.knn, 1, NeighbourCache::kMaxKnn);
  std::size_t idx[NeighbourCache::kMaxKnn];
  double d2[NeighbourCache::kMaxKnn];
  NeighbourCache neighbours(target, static_cast<std::size_t>(k), source.size(),
                            cfg.reuse_correspondences);
  const double max_d2 = cfg.max_correspondence_m * cfg.max_correspondence_m;
  // Prior as four virtual pairs around the weighted source centroid: together they carry the
  // translation information 1/sigma_t^2 and, at distance L = sigma_t/sigma_yaw, the rotation
  // information 1/sigma_yaw^2, in units where one pair of unit weight counts 1/point_sigma^2.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double w_total = 0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    centroid += w_src[i] * source[i];
    w_total += w_src[i];
  }
  if (w_total > 0) centroid /= w_total;
  const double sigma_yaw = std::max(1e-9, deg2rad(cfg.prior_sigma_yaw_deg));
  const double lever_m = cfg.prior_sigma_m / sigma_yaw;
  const double w_virtual = (cfg.point_sigma_m * cfg.point_sigma_m) /
                           (4.0 * std::max(1e-12, cfg.prior_sigma_m * cfg.prior_sigma_m));
  const Eigen::Vector2d virtual_src[4] = {
      centroid + Eigen::Vector2d(lever_m, 0), centroid - Eigen::Vector2d(lever_m, 0),
      centroid + Eigen::Vector2d(0, lever_m), centroid - Eigen::Vector2d(0, lever_m)};
  struct Pair {
    Eigen::Vector2d s, t;
    double w;
  };
  static thread_local std::vector<Pair> buf;
  int pairs = 0;  // the data pairs at the front of buf (the prior's virtual pairs follow)
  double sw_pairs = 0;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    res.iterations = it + 1;
    // Accumulate weighted means and cross-covariance of the pairs.
    double sw = 0, sum_r2 = 0;
    Eigen::Vector2d ms = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
    pairs = 0;
    buf.clear();
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector2d s = res.T_target_source * source[i];
      const std::size_t n = neighbours.find(i, s, idx, d2);
      for (std::size_t j = 0; j < n; ++j) {
        if (d2[j] > max_d2) continue;
        const double r = std::sqrt(d2[j]);
        const double w = w_src[i] * robust_weight(cfg.kernel, r, cfg.kernel_scale_m);
        buf.push_back({s, target.points()[idx[j]], w});
        sw += w;
        sum_r2 += w * d2[j];
        ++pairs;
      }
    }
    res.correspondences = pairs;
    sw_pairs = sw;
    if (cfg.prior_term && pairs >= cfg.min_correspondences && sw > 0) {
      for (const auto& v : virtual_src) {
        buf.push_back({res.T_target_source * v, initial * v, w_virtual});
        sw += w_virtual;
      }
    }
    if (pairs < cfg.min_correspondences || sw <= 0) {
      res.failure = "too few correspondences (" + std::to_string(pairs) + ")";
      res.T_target_source = initial;
      return res;
    }
    for (const auto& p : buf) {
      ms += p.w * p.s;
      mt += p.w * p.t;
    }
    ms /= sw;
    mt /= sw;
    for (const auto& p : buf) H += p.w * (p.s - ms) * (p.t - mt).transpose();
    res.rmse_m = std::sqrt(sum_r2 / std::max(1e-12, sw_pairs));
    // Closed-form 2-D rotation maximising sum w (t - mt) . R (s - ms).
    const double dtheta = std::atan2(H(0, 1) - H(1, 0), H(0, 0) + H(1, 1));
    const Eigen::Rotation2Dd dR(dtheta);
    const Eigen::Vector2d dt = mt - dR * ms;
    Eigen::Isometry2d delta = Eigen::Isometry2d::Identity();
    delta.linear() = dR.toRotationMatrix();
    delta.translation() = dt;
    res.T_target_source = delta * res.T_target_source;
    if (dt.norm() < cfg.converged_translation_m && std::abs(dtheta) < cfg.converged_rotation_rad) {
      res.converged = true;
      break;
    }
  }
  // Heading information of the last iteration's pairs: their weighted spread about their centroid
  // (rotation about it is what a pair set constrains), in units of point_sigma_m.
  Eigen::Vector2d m_pairs = Eigen::Vector2d::Zero();
  for (int i = 0; i < pairs; ++i) m_pairs += buf[i].w * buf[i].s;
  m_pairs /= std::max(1e-12, sw_pairs);
  double spread = 0;
  for (int i = 0; i < pairs; ++i) spread += buf[i].w * (buf[i].s - m_pairs).squaredNorm();
  res.yaw_information_pairs = spread / (cfg.point_sigma_m * cfg.point_sigma_m);
  res.yaw_information_prior = cfg.prior_term ? 1.0 / (sigma_yaw * sigma_yaw) : 0.0;
  const Eigen::Isometry2d corr = initial.inverse() * res.T_target_source;
  const double corr_angle = std::abs(angle_of(corr));
  if (corr.translation().norm() > cfg.max_correction_m ||
      corr_angle > deg2rad(cfg.max_correction_deg)) {
    res.failure = "diverged: correction from the prior too large";
    res.T_target_source = initial;
    return res;
  }
  res.success = true;
  return res;
}

}  // namespace tiro
