#include "tiro/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace tiro::sim {

MaterialProps material_props(Material m) {
  switch (m) {
    case Material::kAsphalt:
      return {0.02, 0};
    case Material::kGravel:
      return {0.06, 0};
    case Material::kForestFloor:
      return {0.05, 0};
    case Material::kGrass:
      return {0.04, 0};
    case Material::kRock:
      return {0.5, 0};
    case Material::kSnow:
      return {0.08, 0};
    case Material::kConcrete:
      return {1.0, 0};
    case Material::kMetal:
      return {3.0, 0};
    case Material::kWood:
      return {0.35, 0};
    case Material::kFoliage:
      return {0.08, 0.6};
    case Material::kCount:
      break;
  }
  return {0.1, 0};
}

Heightfield::Heightfield(double x0, double y0, double cell, int nx, int ny)
    : x0_(x0),
      y0_(y0),
      cell_(cell),
      nx_(nx),
      ny_(ny),
      h_(std::size_t(nx) * ny, 0.f),
      mat_(std::size_t(nx) * ny, Material::kGravel) {}

bool Heightfield::contains(double x, double y) const {
  return x >= x0_ && y >= y0_ && x < x0_ + (nx_ - 1) * cell_ && y < y0_ + (ny_ - 1) * cell_;
}

double Heightfield::height(double x, double y) const {
  const double fx = std::clamp((x - x0_) / cell_, 0.0, nx_ - 1.001);
  const double fy = std::clamp((y - y0_) / cell_, 0.0, ny_ - 1.001);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double u = fx - i, v = fy - j;
  const float* r0 = &h_[std::size_t(j) * nx_ + i];
  const float* r1 = r0 + nx_;
  return (1 - v) * ((1 - u) * r0[0] + u * r0[1]) + v * ((1 - u) * r1[0] + u * r1[1]);
}

Eigen::Vector3d Heightfield::normal(double x, double y) const {
  const double e = cell_;
  const double dx = (height(x + e, y) - height(x - e, y)) / (2 * e);
  const double dy = (height(x, y + e) - height(x, y - e)) / (2 * e);
  return Eigen::Vector3d(-dx, -dy, 1.0).normalized();
}

Material Heightfield::material(double x, double y) const {
  const int i = std::clamp(static_cast<int>(std::lround((x - x0_) / cell_)), 0, nx_ - 1);
  const int j = std::clamp(static_cast<int>(std::lround((y - y0_) / cell_)), 0, ny_ - 1);
  return mat_[std::size_t(j) * nx_ + i];
}

float Heightfield::texture(double x, double y) const {
  if (tex_.empty()) return 1.f;
  const int i = std::clamp(static_cast<int>((x - x0_) / cell_), 0, nx_ - 1);
  const int j = std::clamp(static_cast<int>((y - y0_) / cell_), 0, ny_ - 1);
  return tex_[std::size_t(j) * nx_ + i];
}

void Heightfield::fill_texture(std::uint64_t seed, double sigma) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  tex_.resize(h_.size());
  for (auto& t : tex_) t = float(std::exp(sigma * N(rng) - 0.5 * sigma * sigma));
}

void Heightfield::update_max() {
  max_h_ = h_.empty() ? 0 : *std::max_element(h_.begin(), h_.end());
}

namespace {

// Ray/primitive intersection: nearest t in (0, max_r], with the surface normal.
bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_r,
               double& t_out, Eigen::Vector3d& n_out) {
  switch (p.kind) {
    case Primitive::Kind::kSphere: {
      const Eigen::Vector3d oc = o - p.center;
      const double b = oc.dot(d), c = oc.squaredNorm() - p.size.x() * p.size.x();
      const double disc = b * b - c;
      if (disc < 0) return false;
      const double t = -b - std::sqrt(disc);
      if (t <= 0 || t > max_r) return false;
      t_out = t;
      n_out = (o + t * d - p.center).normalized();
      return true;
    }
    case Primitive::Kind::kCylinder: {
      const double ox = o.x() - p.center.x(), oy = o.y() - p.center.y();
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a < 1e-12) return false;
      const double b = ox * d.x() + oy * d.y(), c = ox * ox + oy * oy - p.size.x() * p.size.x();
      const double disc = b * b - a * c;
      if (disc < 0) return false;
      const double t = (-b - std::sqrt(disc)) / a;
      if (t <= 0 || t > max_r) return false;
      const double z = o.z() + t * d.z();
      if (z < p.center.z() || z > p.center.z() + p.size.z()) return false;
      t_out = t;
      n_out = Eigen::Vector3d(ox + t * d.x(), oy + t * d.y(), 0).normalized();
      return true;
    }
    case Primitive::Kind::kBox: {
      // Slab test in the box's yawed frame.
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      const Eigen::Vector3d rel = o - p.center;
      const Eigen::Vector3d lo(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y(), rel.z());
      const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      const Eigen::Vector3d bmin(-p.size.x(), -p.size.y(), 0),
          bmax(p.size.x(), p.size.y(), p.size.z());
      double tmin = 0, tmax = max_r;
      int axis = -1;
      double sign = 1;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(ld[k]) < 1e-12) {
          if (lo[k] < bmin[k] || lo[k] > bmax[k]) return false;
          continue;
        }
        double t1 = (bmin[k] - lo[k]) / ld[k], t2 = (bmax[k] - lo[k]) / ld[k];
        double sg = -1;
        if (t1 > t2) {
          std::swap(t1, t2);
          sg = 1;
        }
        if (t1 > tmin) {
          tmin = t1;
          axis = k;
          sign = sg;
        }
        tmax = std::min(tmax, t2);
        if (tmin > tmax) return false;
      }
      if (axis < 0 || tmin <= 0) return false;  // origin inside the box
      Eigen::Vector3d ln = Eigen::Vector3d::Zero();
      ln[axis] = sign;
      t_out = tmin;
      n_out = Eigen::Vector3d(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z());
      return true;
    }
  }
  return false;
}

double top_of(const Primitive& p) {
  switch (p.kind) {
    case Primitive::Kind::kSphere:
      return p.center.z() + p.size.x();
    default:
      return p.center.z() + p.size.z();
  }
}

double footprint_radius(const Primitive& p) {
  switch (p.kind) {
    case Primitive::Kind::kBox:
      return std::hypot(p.size.x(), p.size.y());
    default:
      return p.size.x();
  }
}

}  // namespace

void World::finalise(double bucket_m) {
  bucket_ = bucket_m;
  double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
  top_ = terrain.max_height();
  for (const auto& p : primitives) {
    const double r = footprint_radius(p);
    xmin = std::min(xmin, p.center.x() - r);
    ymin = std::min(ymin, p.center.y() - r);
    xmax = std::max(xmax, p.center.x() + r);
    ymax = std::max(ymax, p.center.y() + r);
    top_ = std::max(top_, top_of(p));
  }
  buckets_.clear();
  if (primitives.empty()) {
    bnx_ = bny_ = 0;
    return;
  }
  bx0_ = xmin;
  by0_ = ymin;
  bnx_ = static_cast<int>((xmax - xmin) / bucket_) + 1;
  bny_ = static_cast<int>((ymax - ymin) / bucket_) + 1;
  buckets_.assign(std::size_t(bnx_) * bny_, {});
  for (std::uint32_t k = 0; k < primitives.size(); ++k) {
    const auto& p = primitives[k];
    const double r = footprint_radius(p);
    const int i0 = std::max(0, int((p.center.x() - r - bx0_) / bucket_));
    const int i1 = std::min(bnx_ - 1, int((p.center.x() + r - bx0_) / bucket_));
    const int j0 = std::max(0, int((p.center.y() - r - by0_) / bucket_));
    const int j1 = std::min(bny_ - 1, int((p.center.y() + r - by0_) / bucket_));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) buckets_[std::size_t(j) * bnx_ + i].push_back(k);
  }
}

bool World::terrain_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_r,
                        RayHit& hit) const {
  // March in steps of one terrain cell and refine the first crossing by bisection.
  const double step = terrain.cell_m();
  double prev_t = 0;
  if (o.z() < terrain.height(o.x(), o.y())) return false;  // origin below ground (should not happen)
  const double top = terrain.max_height();
  for (double t = step; t <= max_r + 1e-9; t += step) {
    const Eigen::Vector3d q = o + t * d;
    if (d.z() > 0 && q.z() > top) return false;  // climbing above all terrain
    const double gap = q.z() - terrain.height(q.x(), q.y());
    if (gap < 0) {
      double a = prev_t, b = t;
      for (int it = 0; it < 8; ++it) {
        const double m = 0.5 * (a + b);
        const Eigen::Vector3d qm = o + m * d;
        (qm.z() - terrain.height(qm.x(), qm.y()) < 0 ? b : a) = m;
      }
      const Eigen::Vector3d qh = o + b * d;
      hit = {b, terrain.normal(qh.x(), qh.y()), terrain.material(qh.x(), qh.y()), true};
      return true;
    }
    prev_t = t;
  }
  return false;
}

void World::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_r,
                 std::vector<RayHit>& hits) const {
  hits.clear();
  RayHit ground{};
  double limit = max_r;
  if (terrain_hit(o, d, max_r, ground)) limit = ground.range_m;
  // Primitive candidates from the buckets the ray's ground track crosses.
  if (bnx_ > 0) {
    const double dxy = std::hypot(d.x(), d.y());
    const double step = bucket_ * 0.5;
    const double reach = dxy > 1e-9 ? limit * dxy : 0.0;
    static thread_local std::vector<std::uint32_t> seen;
    seen.clear();
    for (double s = 0; s <= reach + bucket_; s += step) {
      const double x = o.x() + (dxy > 1e-9 ? d.x() / dxy * s : 0),
                   y = o.y() + (dxy > 1e-9 ? d.y() / dxy * s : 0);
      const int i = int((x - bx0_) / bucket_), j = int((y - by0_) / bucket_);
      if (i < 0 || j < 0 || i >= bnx_ || j >= bny_) continue;
      for (std::uint32_t k : buckets_[std::size_t(j) * bnx_ + i]) {
        if (std::find(seen.begin(), seen.end(), k) != seen.end()) continue;
        seen.push_back(k);
        double t;
        Eigen::Vector3d n;
        if (!intersect(primitives[k], o, d, limit, t, n)) continue;
        const Eigen::Vector3d q = o + t * d;
        if (q.z() < terrain.height(q.x(), q.y())) continue;  // buried (e.g. under snow)
        hits.push_back({t, n, primitives[k].material, false});
      }
    }
  }
  std::sort(hits.begin(), hits.end(),
            [](const RayHit& a, const RayHit& b) { return a.range_m < b.range_m; });
  // Keep semi-transparent hits up to and including the first opaque one.
  std::size_t keep = 0;
  for (; keep < hits.size(); ++keep)
    if (material_props(hits[keep].material).transmission <= 0) {
      ++keep;
      break;
    }
  hits.resize(std::min(keep, hits.size()));
  const bool opaque_before_ground = !hits.empty() &&
                                    material_props(hits.back().material).transmission <= 0 &&
                                    hits.back().range_m < limit;
  if (limit < max_r && !opaque_before_ground) hits.push_back(ground);
}

}  // namespace tiro::sim
