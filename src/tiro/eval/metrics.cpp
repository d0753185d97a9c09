#include "tiro/eval/metrics.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace tiro::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Umeyama (1991) without scale: maps est points onto ref points.
Rigid umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
              std::size_t n) {
  n = std::min({n, est.size(), ref.size()});
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mx += est[i];
    my += ref[i];
  }
  mx /= double(n);
  my /= double(n);
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) sigma += (ref[i] - my) * (est[i] - mx).transpose();
  sigma /= double(n);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Rigid r;
  r.R = svd.matrixU() * S * svd.matrixV().transpose();
  r.t = my - r.R * mx;
  return r;
}

// fomo-sdk's Kabsch: both centred on their first point, rotation from the first int(0.25 N).
Rigid kabsch_first_quarter(const std::vector<Eigen::Vector3d>& est,
                           const std::vector<Eigen::Vector3d>& ref) {
  const std::size_t n = static_cast<std::size_t>(0.25 * double(ref.size()));
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) H += (est[i] - est[0]) * (ref[i] - ref[0]).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d V = svd.matrixV();
  Rigid r;
  r.R = V * svd.matrixU().transpose();
  if (r.R.determinant() < 0) {
    V.col(2) *= -1;
    r.R = V * svd.matrixU().transpose();
  }
  r.t = ref[0] - est[0];
  return r;
}

std::vector<double> moving_average_valid(const std::vector<double>& x, int w) {
  std::vector<double> out;
  if (static_cast<int>(x.size()) < w) return out;
  for (std::size_t i = 0; i + w <= x.size(); ++i) {
    double s = 0;
    for (int k = 0; k < w; ++k) s += x[i + k];
    out.push_back(s / w);
  }
  return out;
}

std::vector<double> speeds(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p) {
  std::vector<double> v;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double dt = t[i + 1] - t[i];
    v.push_back(dt > 0 ? (p[i + 1] - p[i]).norm() / dt : 0.0);
  }
  return v;
}

// The horizontal counterpart of umeyama / kabsch_first_quarter: a rotation about z only.
// Points of a planar run all have z = 0, and a 3-D fit of a nearly straight stretch is then free
// to turn the run over about its own line (a 180 deg roll), which mirrors the plane: seen on a
// run whose first quarter was straight, an estimate that was right to 0.4 % (KITTI) scored 50 m.
Rigid yaw_fit(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
              std::size_t n, bool centre_on_first) {
  n = std::min({n, est.size(), ref.size()});
  Eigen::Vector2d mx = Eigen::Vector2d::Zero(), my = Eigen::Vector2d::Zero();
  if (centre_on_first) {
    mx = est[0].head<2>();
    my = ref[0].head<2>();
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      mx += est[i].head<2>();
      my += ref[i].head<2>();
    }
    mx /= double(n);
    my /= double(n);
  }
  double dot = 0, cross = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = est[i].head<2>() - mx, r = ref[i].head<2>() - my;
    dot += e.dot(r);
    cross += e.x() * r.y() - e.y() * r.x();
  }
  Rigid out;
  out.R = Eigen::AngleAxisd(std::atan2(cross, dot), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d mx3(mx.x(), mx.y(), 0), my3(my.x(), my.y(), 0);
  out.t = my3 - out.R * mx3;
  return out;
}

Eigen::Isometry3d planarize(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation() << T.translation().x(), T.translation().y(), 0.0;
  return out;
}

}  // namespace

Alignment parse_alignment(const std::string& name) {
  if (name == "none") return Alignment::kNone;
  if (name == "kabsch") return Alignment::kKabsch;
  if (name == "start") return Alignment::kStart;
  if (name == "full") return Alignment::kFull;
  throw std::invalid_argument("unknown alignment '" + name +
                              "' (expected none, kabsch, start or full)");
}

std::string to_string(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return "none";
    case Alignment::kKabsch:
      return "kabsch";
    case Alignment::kStart:
      return "start";
    case Alignment::kFull:
      return "full";
  }
  return "?";
}

Association associate(const std::vector<double>& ref_t, const std::vector<double>& est_t,
                      double max_diff, double est_offset) {
  Association a;
  const bool est_longer = est_t.size() > ref_t.size();
  const auto& shorter = est_longer ? ref_t : est_t;
  const auto& longer = est_longer ? est_t : ref_t;
  // Shift applies to est; express it as an offset on `longer` relative to `shorter`.
  const double longer_offset = est_longer ? est_offset : 0.0;
  const double shorter_offset = est_longer ? 0.0 : est_offset;
  std::size_t j = 0;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const double s = shorter[i] + shorter_offset;
    // Both lists are sorted: advance j to the nearest stamp (first on ties, like argmin).
    while (j + 1 < longer.size() &&
           std::abs(longer[j + 1] + longer_offset - s) < std::abs(longer[j] + longer_offset - s))
      ++j;
    if (std::abs(longer[j] + longer_offset - s) <= max_diff) {
      (est_longer ? a.ref_index : a.est_index).push_back(static_cast<int>(i));
      (est_longer ? a.est_index : a.ref_index).push_back(static_cast<int>(j));
    }
  }
  return a;
}

double estimate_time_offset_s(const std::vector<double>& ref_t,
                              const std::vector<Eigen::Vector3d>& ref_p,
                              const std::vector<double>& est_t,
                              const std::vector<Eigen::Vector3d>& est_p) {
  constexpr int kSmoothing = 5;
  constexpr double kMovingSpeed = 0.5;  // m/s
  constexpr int kAssumedRateHz = 10;    // fomo-sdk assumes 10 Hz GNSS
  constexpr int kWindow = 100 * kAssumedRateHz;
  const auto sr = moving_average_valid(speeds(ref_t, ref_p), kSmoothing);
  const auto se = moving_average_valid(speeds(est_t, est_p), kSmoothing);
  if (sr.empty() || se.empty()) return 0.0;
  auto first_moving = [](const std::vector<double>& s) {
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s[i] > kMovingSpeed) return static_cast<long>(i);
    return 0L;
  };
  const long ir = first_moving(sr), ie = first_moving(se);
  const long ir0 = ir < 10 ? 0 : ir - 10, ie0 = ie < 10 ? 0 : ie - 10;
  const std::vector<double> a(sr.begin() + ir0,
                              sr.begin() + std::min<long>(sr.size(), ir + kWindow));
  const std::vector<double> v(se.begin() + ie0,
                              se.begin() + std::min<long>(se.size(), ie + kWindow));
  const long na = a.size(), nv = v.size();
  // Full cross-correlation c[k] = sum_n a[n + k] v[n], k in [-(nv-1), na-1]; first maximum.
  double best = -std::numeric_limits<double>::infinity();
  long best_index = 0;
  for (long idx = 0; idx < na + nv - 1; ++idx) {
    const long k = idx - (nv - 1);
    double c = 0;
    for (long n = std::max(0L, -k); n < nv && n + k < na; ++n) c += a[n + k] * v[n];
    if (c > best) {
      best = c;
      best_index = idx;
    }
  }
  // fomo-sdk adds 1 to the argmax "to account for 'full'"; kept for comparability.
  const long lag = (best_index + 1) - (nv - 1);
  return static_cast<double>(lag + (ir0 - ie0)) / kAssumedRateHz;
}

std::vector<std::pair<int, int>> consecutive_pairs_by_path(const std::vector<Eigen::Vector3d>& p,
                                                           double delta) {
  std::vector<int> ids;
  double path = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i > 0) path += (p[i] - p[i - 1]).norm();
    if (path >= delta) {
      ids.push_back(static_cast<int>(i));
      path = 0;
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t k = 0; k + 1 < ids.size(); ++k) pairs.push_back({ids[k], ids[k + 1]});
  return pairs;
}

KittiResult kitti_metric(const std::vector<Eigen::Isometry3d>& ref,
                         const std::vector<Eigen::Isometry3d>& est,
                         const std::vector<double>& lengths, int step, bool rotation_valid) {
  KittiResult out;
  const std::size_t n = std::min(ref.size(), est.size());
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    dist[i] = dist[i - 1] + (ref[i].translation() - ref[i - 1].translation()).norm();
  std::vector<double> sum_t(lengths.size(), 0), sum_r(lengths.size(), 0);
  std::vector<int> count(lengths.size(), 0);
  double all_t = 0, all_r = 0;
  for (std::size_t first = 0; first < n; first += step) {
    for (std::size_t L = 0; L < lengths.size(); ++L) {
      std::size_t last = first;
      while (last < n && !(dist[last] > dist[first] + lengths[L])) ++last;
      if (last >= n) continue;
      const Eigen::Isometry3d d_ref = ref[first].inverse() * ref[last];
      const Eigen::Isometry3d d_est = est[first].inverse() * est[last];
      const Eigen::Isometry3d E = d_est.inverse() * d_ref;
      const double t_err = E.translation().norm() / lengths[L];
      const double c = std::clamp(0.5 * (E.linear().trace() - 1.0), -1.0, 1.0);
      const double r_err = std::acos(c) / lengths[L];
      sum_t[L] += t_err;
      sum_r[L] += r_err;
      ++count[L];
      all_t += t_err;
      all_r += r_err;
      ++out.segments;
    }
  }
  constexpr double kDegPer100m = 180.0 / std::numbers::pi * 100.0;
  for (std::size_t L = 0; L < lengths.size(); ++L) {
    KittiLength k;
    k.length_m = lengths[L];
    k.segments = count[L];
    k.t_err_pct = count[L] ? 100.0 * sum_t[L] / count[L] : kNaN;
    k.r_err_deg_per_100m = count[L] && rotation_valid ? kDegPer100m * sum_r[L] / count[L] : kNaN;
    out.per_length.push_back(k);
  }
  out.t_err_pct = out.segments ? 100.0 * all_t / out.segments : kNaN;
  out.r_err_deg_per_100m =
      out.segments && rotation_valid ? kDegPer100m * all_r / out.segments : kNaN;
  return out;
}

EvalResult evaluate(const Trajectory& reference, const Trajectory& estimate,
                    const EvalOptions& opt) {
  if (reference.empty() || estimate.empty()) throw std::invalid_argument("empty trajectory");
  Trajectory ref = reference, est = estimate;
  if (opt.planar) {
    for (auto& p : ref) p.T_world_body = planarize(p.T_world_body);
    for (auto& p : est) p.T_world_body = planarize(p.T_world_body);
  }
  EvalResult r;
  r.ref_has_orientation = std::any_of(ref.begin(), ref.end(), [](const StampedPose& p) {
    return !p.T_world_body.linear().isIdentity(1e-12);
  });

  std::vector<double> ref_t, est_t;
  for (const auto& p : ref) ref_t.push_back(p.t_s);
  for (const auto& p : est) est_t.push_back(p.t_s);
  auto do_associate = [&](double shift) {
    if (!opt.associate_by_index) return associate(ref_t, est_t, opt.max_time_diff_s, shift);
    Association a;
    for (std::size_t i = 0; i < std::min(ref.size(), est.size()); ++i) {
      a.ref_index.push_back(static_cast<int>(i));
      a.est_index.push_back(static_cast<int>(i));
    }
    return a;
  };
  Association assoc = do_associate(0.0);
  if (assoc.ref_index.empty())
    throw std::invalid_argument("no estimate stamp is within " +
                                std::to_string(opt.max_time_diff_s) + " s of a reference stamp");
  if (opt.estimate_time_offset && !opt.associate_by_index) {
    std::vector<double> rt, et;
    std::vector<Eigen::Vector3d> rp, ep;
    for (std::size_t k = 0; k < assoc.ref_index.size(); ++k) {
      rt.push_back(ref_t[assoc.ref_index[k]]);
      rp.push_back(ref[assoc.ref_index[k]].T_world_body.translation());
      et.push_back(est_t[assoc.est_index[k]]);
      ep.push_back(est[assoc.est_index[k]].T_world_body.translation());
    }
    r.time_shift_s = estimate_time_offset_s(rt, rp, et, ep);
    assoc = do_associate(r.time_shift_s);
    if (assoc.ref_index.empty())
      throw std::invalid_argument("no association left after the time shift");
  }
  const std::size_t n = assoc.ref_index.size();
  r.n_associated = static_cast<int>(n);

  std::vector<Eigen::Isometry3d> ref_T(n), est_T(n);
  for (std::size_t k = 0; k < n; ++k) {
    ref_T[k] = ref[assoc.ref_index[k]].T_world_body;
    est_T[k] = est[assoc.est_index[k]].T_world_body;
    r.t_s.push_back(ref_t[assoc.ref_index[k]]);
  }
  // fomo-sdk moves both to the origin before aligning (except with no alignment at all).
  if (opt.alignment != Alignment::kNone) {
    const Eigen::Vector3d r0 = ref_T[0].translation(), e0 = est_T[0].translation();
    for (std::size_t k = 0; k < n; ++k) {
      ref_T[k].translation() -= r0;
      est_T[k].translation() -= e0;
    }
  }
  std::vector<Eigen::Vector3d> rp(n), ep(n);
  for (std::size_t k = 0; k < n; ++k) {
    rp[k] = ref_T[k].translation();
    ep[k] = est_T[k].translation();
  }
  Rigid align;
  if (opt.planar) {
    if (opt.alignment == Alignment::kKabsch)
      align = yaw_fit(ep, rp, static_cast<std::size_t>(0.25 * double(n)), true);
    if (opt.alignment == Alignment::kStart) align = yaw_fit(ep, rp, 1000, false);
    if (opt.alignment == Alignment::kFull) align = yaw_fit(ep, rp, n, false);
  } else {
    if (opt.alignment == Alignment::kKabsch) align = kabsch_first_quarter(ep, rp);
    if (opt.alignment == Alignment::kStart) align = umeyama(ep, rp, 1000);
    if (opt.alignment == Alignment::kFull) align = umeyama(ep, rp, n);
  }
  r.alignment_tilt_deg = std::acos(std::clamp(align.R(2, 2), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  for (std::size_t k = 0; k < n; ++k) {
    ep[k] = align.R * ep[k] + align.t;
    est_T[k].linear() = align.R * est_T[k].linear();
    est_T[k].translation() = ep[k];
  }

  double se = 0;
  for (std::size_t k = 0; k < n; ++k) se += (ep[k] - rp[k]).squaredNorm();
  r.ape_rmse_m = std::sqrt(se / double(n));
  r.final_error_m = (ep.back() - rp.back()).norm();
  for (std::size_t k = 1; k < n; ++k) r.ref_path_length_m += (rp[k] - rp[k - 1]).norm();

  for (double delta : opt.rte_deltas_m) {
    RteResult rte;
    rte.delta_m = delta;
    double sum = 0;
    for (const auto& [i, j] : consecutive_pairs_by_path(rp, delta)) {
      sum += ((ep[j] - ep[i]) - (rp[j] - rp[i])).squaredNorm();
      ++rte.segments;
    }
    rte.rmse_m = rte.segments ? std::sqrt(sum / rte.segments) : kNaN;
    rte.rte_pct = 100.0 * rte.rmse_m / delta;
    r.rte.push_back(rte);
  }
  r.rte100_pct = r.rte.empty() ? kNaN : r.rte.front().rte_pct;

  // Position-only ground truth: compare relative positions in the world frame, as FoMo does.
  if (!r.ref_has_orientation)
    for (std::size_t k = 0; k < n; ++k) est_T[k].linear().setIdentity();
  r.kitti =
      kitti_metric(ref_T, est_T, opt.kitti_lengths_m, opt.kitti_step_frames, r.ref_has_orientation);
  r.ref_positions = std::move(rp);
  r.est_positions = std::move(ep);
  return r;
}

}  // namespace tiro::eval
