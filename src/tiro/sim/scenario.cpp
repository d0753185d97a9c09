#include "tiro/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <numbers>
#include <random>
#include <stdexcept>

namespace tiro::sim {
namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Seeded 2-D value noise with smooth interpolation, summed over octaves (fBm).
class ValueNoise {
 public:
  explicit ValueNoise(std::uint64_t seed) : seed_(seed) {}
  double operator()(double x, double y) const {
    const double fx = std::floor(x), fy = std::floor(y);
    const double u = smooth(x - fx), v = smooth(y - fy);
    const long ix = long(fx), iy = long(fy);
    const double a = lattice(ix, iy), b = lattice(ix + 1, iy), c = lattice(ix, iy + 1),
                 d = lattice(ix + 1, iy + 1);
    return (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * c + u * d);
  }
  double fbm(double x, double y, int octaves) const {
    double sum = 0, amp = 1, norm = 0, f = 1;
    for (int o = 0; o < octaves; ++o) {
      sum += amp * (*this)(x * f + 17.3 * o, y * f - 9.1 * o);
      norm += amp;
      amp *= 0.5;
      f *= 2;
    }
    return sum / norm;
  }

 private:
  static double smooth(double t) { return t * t * (3 - 2 * t); }
  double lattice(long i, long j) const {
    std::uint64_t h = seed_ ^ (std::uint64_t(i) * 0x9E3779B97F4A7C15ULL) ^
                      (std::uint64_t(j) * 0xC2B2AE3D27D4EB4FULL);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return double(h >> 11) / double(1ULL << 53) * 2.0 - 1.0;  // [-1, 1)
  }
  std::uint64_t seed_;
};

struct PathCloud {
  const Path& p;
  std::size_t kdtree_get_point_count() const { return p.s.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return d == 0 ? p.x[i] : p.y[i]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using PathTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PathCloud>, PathCloud,
                                        2, std::size_t>;

// Path-local coordinates of a point: arclength of the nearest sample and signed lateral offset
// (positive to the left of the direction of travel).
struct Local {
  double s, d;
};
Local to_local(const PathTree& tree, const Path& path, double x, double y) {
  std::size_t idx;
  double d2;
  const double q[2] = {x, y};
  tree.knnSearch(q, 1, &idx, &d2);
  const double hx = std::cos(path.heading[idx]), hy = std::sin(path.heading[idx]);
  const double dx = x - path.x[idx], dy = y - path.y[idx];
  return {path.s[idx] + dx * hx + dy * hy, -dx * hy + dy * hx};
}

void finish_path(Path& p) {
  const std::size_t n = p.x.size();
  p.s.assign(n, 0);
  for (std::size_t i = 1; i < n; ++i)
    p.s[i] = p.s[i - 1] + std::hypot(p.x[i] - p.x[i - 1], p.y[i] - p.y[i - 1]);
  p.heading.resize(n);
  p.curvature.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? (p.closed ? n - 2 : 0) : i - 1;
    const std::size_t b = i + 1 == n ? (p.closed ? 1 : n - 1) : i + 1;
    p.heading[i] = std::atan2(p.y[b] - p.y[a], p.x[b] - p.x[a]);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double dpsi = std::remainder(p.heading[i + 1] - p.heading[i - 1], 2 * kPi);
    p.curvature[i] = dpsi / std::max(1e-6, p.s[i + 1] - p.s[i - 1]);
  }
}

// Resample a dense polyline to uniform spacing.
Path resample(const std::vector<double>& xs, const std::vector<double>& ys, bool closed,
              double ds) {
  std::vector<double> cum(xs.size(), 0);
  for (std::size_t i = 1; i < xs.size(); ++i)
    cum[i] = cum[i - 1] + std::hypot(xs[i] - xs[i - 1], ys[i] - ys[i - 1]);
  Path p;
  p.closed = closed;
  std::size_t k = 0;
  for (double s = 0; s <= cum.back() + 1e-9; s += ds) {
    while (k + 2 < cum.size() && cum[k + 1] < s) ++k;
    const double f = (s - cum[k]) / std::max(1e-12, cum[k + 1] - cum[k]);
    p.x.push_back(xs[k] + f * (xs[k + 1] - xs[k]));
    p.y.push_back(ys[k] + f * (ys[k + 1] - ys[k]));
  }
  if (closed) {
    p.x.back() = p.x.front();
    p.y.back() = p.y.front();
  }
  finish_path(p);
  return p;
}

// Height offset of the quarry profile at quarry-local arclength u, and its cross slope.
struct QuarryShape {
  double dz = 0, cross_slope = 0, bumps = 0;
  bool inside = false;
  bool floor = false;
};
QuarryShape quarry_shape(const QuarryConfig& q, double u) {
  QuarryShape r;
  const double u0 = q.approach_m, u1 = u0 + q.downhill_length_m, u2 = u1 + q.floor_length_m,
               u3 = u2 + q.uphill_length_m;
  if (u < 0 || u > u3 + q.approach_m) return r;
  r.inside = true;
  const double drop = q.downhill_length_m * std::tan(deg(q.downhill_slope_deg));
  const double climb = q.uphill_length_m * std::tan(deg(q.uphill_slope_deg));
  // Downhill with 1.5 m rounded edges.
  auto ramp = [](double x, double a, double b) { return std::clamp((x - a) / (b - a), 0.0, 1.0); };
  const double down = drop * ramp(u, u0, u1);
  const double up = climb * ramp(u, u2, u3);
  r.dz = -down + up;
  r.floor = u >= u1 && u <= u3;
  // Creek ditch with steep banks in the middle of the floor.
  const double uc = u1 + 0.5 * q.floor_length_m;
  const double half = 0.5 * q.ditch_width_m;
  const double a = std::abs(u - uc);
  if (a < half) r.dz -= q.ditch_depth_m * (1.0 - smoothstep(half - q.ditch_bank_m, half, a));
  // Cross slope builds up along the uphill.
  r.cross_slope =
      deg(q.cross_slope_deg) * smoothstep(u2, u2 + 10, u) * (1 - smoothstep(u3 - 5, u3, u));
  r.bumps = (u > u1 && u < u3) ? 1.0 : 0.0;
  return r;
}

}  // namespace

Season parse_season(const std::string& s) {
  if (s == "summer") return Season::kSummer;
  if (s == "fall") return Season::kFall;
  if (s == "winter") return Season::kWinter;
  if (s == "spring") return Season::kSpring;
  throw std::invalid_argument("unknown season '" + s +
                              "' (expected summer, fall, winter or spring)");
}
std::string to_string(Season s) {
  switch (s) {
    case Season::kSummer:
      return "summer";
    case Season::kFall:
      return "fall";
    case Season::kWinter:
      return "winter";
    case Season::kSpring:
      return "spring";
  }
  return "?";
}

ScenarioConfig default_scenario(const std::string& name, Season season, std::uint64_t seed) {
  ScenarioConfig c;
  c.name = name;
  c.season = season;
  c.seed = seed;
  if (name == "red") {
    c.loop_length_m = 300;
    c.max_speed_m_s = 1.6;
    c.roughness_m = 0.015;
  } else if (name == "orange" || name == "quarry") {
    c.loop_length_m = 2000;
    c.max_speed_m_s = 2.2;
    c.hill_amplitude_m = 5.0;
    c.roughness_m = 0.04;
    c.buildings = 4;
    c.parked_cars = 4;
    c.poles = 4;
    c.urban_trees_per_100m = 0;
    c.trees_per_100m2_corridor = 3.0;
    c.trees_per_100m2_sparse = 0.4;
    c.rocks_per_100m = 6;
    c.quarry.enabled = true;
    c.quarry.start_s_m = 700;
    if (name == "quarry") {
      c.closed_loop = false;
      c.loop_length_m = 230;
      c.quarry.start_s_m = 15;
      c.buildings = 0;
      c.parked_cars = 0;
      c.poles = 0;
    }
  } else {
    throw std::invalid_argument("unknown scenario '" + name + "' (expected red, orange or quarry)");
  }
  if (season == Season::kWinter) {
    c.snow_depth_m = name == "red" ? 0.4 : 0.8;
    c.snowbank_height_m = name == "red" ? 0.6 : 1.0;
  } else if (season == Season::kSpring) {
    c.snow_depth_m = 0.25;
    c.snowbank_height_m = 0.4;
  }
  return c;
}

Path make_path(const ScenarioConfig& c) {
  std::vector<double> xs, ys;
  if (c.name == "red") {
    // Rounded rectangle around the central building; perimeter = loop_length_m.
    const double r = 12, aspect = 100.0 / 60.0;
    const double straight_sum = (c.loop_length_m - 2 * kPi * r) / 2;  // (w-2r) + (h-2r)
    const double h = (straight_sum + 4 * r) / (1 + aspect), w = aspect * h;
    // Counter-clockwise from the middle of the south side: corners SE, NE, NW, SW.
    const double cx[4] = {w / 2 - r, w / 2 - r, -w / 2 + r, -w / 2 + r};
    const double cy[4] = {-h / 2 + r, h / 2 - r, h / 2 - r, -h / 2 + r};
    xs.push_back(0.0);
    ys.push_back(-h / 2);
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i <= 60; ++i) {
        const double a = -kPi / 2 + kPi / 2 * k + kPi / 2 * i / 60.0;
        xs.push_back(cx[k] + r * std::cos(a));
        ys.push_back(cy[k] + r * std::sin(a));
      }
    xs.push_back(0.0);
    ys.push_back(-h / 2);
  } else if (c.closed_loop) {
    std::mt19937_64 rng(c.seed * 7919 + 11);
    std::uniform_real_distribution<double> ph(0, 2 * kPi);
    const double p1 = ph(rng), p2 = ph(rng);
    std::vector<double> rx, ry;
    for (int i = 0; i <= 4000; ++i) {
      const double a = 2 * kPi * i / 4000.0;
      const double rr = 1 + 0.12 * std::sin(3 * a + p1) + 0.06 * std::sin(5 * a + p2);
      rx.push_back(rr * std::cos(a));
      ry.push_back(rr * std::sin(a));
    }
    double len = 0;
    for (std::size_t i = 1; i < rx.size(); ++i)
      len += std::hypot(rx[i] - rx[i - 1], ry[i] - ry[i - 1]);
    const double scale = c.loop_length_m / len;
    for (std::size_t i = 0; i < rx.size(); ++i) {
      // Start at the bottom of the loop heading east (counter-clockwise).
      xs.push_back(scale * rx[i]);
      ys.push_back(scale * ry[i]);
    }
  } else {
    // Open gentle arc (the quarry section alone).
    const double radius = 160;
    for (int i = 0; i <= 400; ++i) {
      const double a = c.loop_length_m / radius * i / 400.0;
      xs.push_back(radius * std::sin(a));
      ys.push_back(radius * (1 - std::cos(a)));
    }
  }
  return resample(xs, ys, c.closed_loop || c.name == "red", 0.25);
}

World make_world(const ScenarioConfig& c, const Path& path) {
  World w;
  std::mt19937_64 rng(c.seed);
  const ValueNoise hills(c.seed * 31 + 1), rough(c.seed * 31 + 2), patches(c.seed * 31 + 3);
  double xmin = 1e18, xmax = -1e18, ymin = 1e18, ymax = -1e18;
  for (std::size_t i = 0; i < path.s.size(); ++i) {
    xmin = std::min(xmin, path.x[i]);
    xmax = std::max(xmax, path.x[i]);
    ymin = std::min(ymin, path.y[i]);
    ymax = std::max(ymax, path.y[i]);
  }
  xmin -= c.margin_m;
  ymin -= c.margin_m;
  xmax += c.margin_m;
  ymax += c.margin_m;
  const int nx = int((xmax - xmin) / c.cell_m) + 2, ny = int((ymax - ymin) / c.cell_m) + 2;
  w.terrain = Heightfield(xmin, ymin, c.cell_m, nx, ny);

  PathCloud cloud{path};
  PathTree tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  auto base_height = [&](double x, double y) {
    return c.hill_amplitude_m * hills.fbm(x / c.hill_wavelength_m, y / c.hill_wavelength_m, 3);
  };
  // Road centre height: the base terrain smoothed along the path, plus the quarry profile.
  const std::size_t n = path.s.size();
  std::vector<double> road(n);
  {
    std::vector<double> raw(n);
    for (std::size_t i = 0; i < n; ++i) raw[i] = base_height(path.x[i], path.y[i]);
    const int half = int(15.0 / 0.25);
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0;
      int cnt = 0;
      for (int k = -half; k <= half; ++k) {
        long j = long(i) + k;
        if (path.closed) j = (j % long(n - 1) + long(n - 1)) % long(n - 1);
        if (j < 0 || j >= long(n)) continue;
        s += raw[j];
        ++cnt;
      }
      road[i] = s / cnt;
    }
  }
  auto road_at = [&](double s) {
    const double fs = std::clamp(s / 0.25, 0.0, double(n - 1));
    const std::size_t i = std::min(n - 2, std::size_t(fs));
    const double f = fs - i;
    return road[i] * (1 - f) + road[i + 1] * f;
  };
  const bool red = c.name == "red";
  const Material road_mat = red ? Material::kAsphalt : Material::kGravel;
  const Material ground_mat = red ? Material::kGrass : Material::kForestFloor;
  const double snow = c.snow_depth_m;
  const double rw = c.road_half_width_m;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d p = w.terrain.node(i, j);
      const Local l = to_local(tree, path, p.x(), p.y());
      const double ad = std::abs(l.d);
      const double base =
          base_height(p.x(), p.y()) + c.roughness_m * rough.fbm(p.x() / 2.0, p.y() / 2.0, 2);
      double h = base;
      Material m = ground_mat;
      double snow_here = snow;
      double bank = 0;  // plowed snow piled along the road, height above the road surface
      if (ad < 60) {
        QuarryShape q;
        if (c.quarry.enabled) q = quarry_shape(c.quarry, l.s - c.quarry.start_s_m);
        const double centre = road_at(l.s) + q.dz;
        const double road_h =
            centre + l.d * std::tan(q.cross_slope) +
            q.bumps * c.quarry.bump_amplitude_m * rough.fbm(p.x() / 1.2, p.y() / 1.2, 2);
        if (q.inside && ad > rw) {
          // Quarry: flat rock floor out to the walls, then a steep wall back up to the terrain.
          const double wall = smoothstep(c.quarry.wall_offset_m, c.quarry.wall_offset_m + 3.0, ad);
          const double floor_h = centre + l.d * std::tan(q.cross_slope);
          // Blasted rock walls are rough: metre-scale relief gives the radar something to see.
          const double relief = 1.5 * wall * hills.fbm(p.x() / 3.0, p.y() / 3.0, 2);
          h = floor_h + wall * std::max(0.0, base - floor_h) + relief +
              0.5 * c.quarry.bump_amplitude_m * rough(p.x(), p.y());
          m = Material::kRock;
          snow_here = 0.3 * snow;
        } else {
          const double blend = smoothstep(rw, rw + 6.0, ad);
          h = road_h * (1 - blend) + base * blend;
          if (ad <= rw) {
            m = q.inside ? Material::kRock : road_mat;
            snow_here = snow > 0 ? 0.03 : 0.0;  // plowed road
          }
          if (c.snowbank_height_m > 0 && ad > c.snowbank_offset_m - 1.2 &&
              ad < c.snowbank_offset_m + 1.2 && !q.inside) {
            const double x = (ad - c.snowbank_offset_m) / 1.2;
            bank = c.snowbank_height_m * std::cos(x * kPi / 2) * std::cos(x * kPi / 2);
            m = Material::kSnow;
          }
        }
      }
      if (c.season == Season::kSpring)
        snow_here *= std::max(0.0, patches.fbm(p.x() / 15, p.y() / 15, 2) * 2.0);
      if (snow_here > 0.05 && m != Material::kSnow) m = (ad <= rw ? m : Material::kSnow);
      w.terrain.at(i, j) = float(h + std::max(snow_here, bank));
      w.terrain.material_at(i, j) = m;
    }
  w.terrain.update_max();
  w.terrain.fill_texture(c.seed * 31 + 4, 1.2);

  // Objects, placed in path-local coordinates so they line the route.
  std::uniform_real_distribution<double> U(0, 1);
  auto ground = [&](double x, double y) {
    return w.terrain.height(x, y) - snow;
  };  // under the snow
  auto along = [&](double s, double d) {
    const double fs = std::clamp(s / 0.25, 0.0, double(n - 1));
    const std::size_t i = std::size_t(fs);
    return Eigen::Vector2d(path.x[i] - d * std::sin(path.heading[i]),
                           path.y[i] + d * std::cos(path.heading[i]));
  };
  const double L = path.length();
  auto clear_of_road = [&](const Eigen::Vector2d& p, double r) {
    return std::abs(to_local(tree, path, p.x(), p.y()).d) > rw + 1.5 + r;
  };
  if (red) {
    // The central building the loop goes around, and buildings outside the loop.
    double bx = 0, by = 0;
    for (std::size_t i = 0; i < n; ++i) {
      bx = std::max(bx, std::abs(path.x[i]));
      by = std::max(by, std::abs(path.y[i]));
    }
    w.primitives.push_back({Primitive::Kind::kBox,
                            Material::kConcrete,
                            {0, 0, ground(0, 0)},
                            {bx - 13, by - 13, 12},
                            0});
    for (int k = 0; k < c.buildings; ++k) {
      const double a = 2 * kPi * (k + 0.3 * U(rng)) / std::max(1, c.buildings);
      const double dist = 1.0 + 0.35 + 0.4 * U(rng);
      const Eigen::Vector3d ctr(bx * dist * std::cos(a) * 1.1 + 12 * std::cos(a),
                                by * dist * std::sin(a) * 1.4 + 12 * std::sin(a), 0);
      const Eigen::Vector3d half(6 + 12 * U(rng), 5 + 8 * U(rng), 6 + 14 * U(rng));
      if (!clear_of_road(ctr.head<2>(), std::hypot(half.x(), half.y()))) continue;
      w.primitives.push_back({Primitive::Kind::kBox,
                              Material::kConcrete,
                              {ctr.x(), ctr.y(), ground(ctr.x(), ctr.y())},
                              half,
                              a});
    }
  } else {
    // A few buildings by the start (the campus the loop leaves from).
    for (int k = 0; k < c.buildings; ++k) {
      const double s = L - 40 + 80 * U(rng);
      const double d = (U(rng) < 0.5 ? -1 : 1) * (14 + 20 * U(rng));
      const auto p = along(std::fmod(s + L, L), d);
      w.primitives.push_back({Primitive::Kind::kBox,
                              Material::kConcrete,
                              {p.x(), p.y(), ground(p.x(), p.y())},
                              {5 + 8 * U(rng), 4 + 6 * U(rng), 5 + 6 * U(rng)},
                              2 * kPi * U(rng)});
    }
  }
  for (int k = 0; k < c.parked_cars; ++k) {
    const double s = L * U(rng);
    const double d = (U(rng) < 0.5 ? -1 : 1) * (rw + 2.5 + 3 * U(rng));
    const auto p = along(s, d);
    const std::size_t i = std::min(n - 1, std::size_t(s / 0.25));
    w.primitives.push_back({Primitive::Kind::kBox,
                            Material::kMetal,
                            {p.x(), p.y(), ground(p.x(), p.y())},
                            {2.3, 0.9, 1.5},
                            path.heading[i] + (U(rng) < 0.3 ? kPi / 2 : 0)});
  }
  for (int k = 0; k < c.poles; ++k) {
    const auto p = along(L * U(rng), (U(rng) < 0.5 ? -1 : 1) * (rw + 1.5 + 2 * U(rng)));
    w.primitives.push_back({Primitive::Kind::kCylinder,
                            Material::kMetal,
                            {p.x(), p.y(), ground(p.x(), p.y())},
                            {0.12, 0, 7},
                            0});
  }
  auto add_tree = [&](const Eigen::Vector2d& p) {
    const bool conifer = U(rng) < (red ? 0.3 : 0.7);
    const double h = 6 + 10 * U(rng), r = 0.12 + 0.2 * U(rng);
    const double g = ground(p.x(), p.y());
    w.primitives.push_back(
        {Primitive::Kind::kCylinder, Material::kWood, {p.x(), p.y(), g}, {r, 0, h}, 0});
    double crown = (conifer ? 1.6 : 2.6) * (0.7 + 0.6 * U(rng));
    if (!conifer) {
      if (c.season == Season::kFall) crown *= 0.6;
      if (c.season == Season::kWinter || c.season == Season::kSpring) crown = 0;
    }
    if (crown > 0)
      w.primitives.push_back({Primitive::Kind::kSphere,
                              Material::kFoliage,
                              {p.x(), p.y(), g + 0.65 * h},
                              {crown, 0, 0},
                              0});
  };
  const int urban_trees = int(c.urban_trees_per_100m * L / 100);
  for (int k = 0; k < urban_trees; ++k) {
    const auto p = along(L * U(rng), (U(rng) < 0.5 ? -1 : 1) * (rw + 3 + 10 * U(rng)));
    if (clear_of_road(p, 0.5)) add_tree(p);
  }
  // Forest: Poisson-like sampling on a 5 m lattice around the path.
  if (c.trees_per_100m2_corridor > 0 || c.trees_per_100m2_sparse > 0) {
    for (double y = ymin; y < ymax; y += 5)
      for (double x = xmin; x < xmax; x += 5) {
        const Eigen::Vector2d p(x + 5 * U(rng), y + 5 * U(rng));
        const Local l = to_local(tree, path, p.x(), p.y());
        const double ad = std::abs(l.d);
        bool in_quarry = false;
        if (c.quarry.enabled)
          in_quarry = quarry_shape(c.quarry, l.s - c.quarry.start_s_m).inside && ad < 30;
        if (in_quarry || ad < c.corridor_inner_m) continue;
        const double density =
            ad < c.corridor_outer_m ? c.trees_per_100m2_corridor : c.trees_per_100m2_sparse;
        if (U(rng) < density * 25.0 / 100.0) add_tree(p);
      }
  }
  // Rocks (half buried; deep snow hides the small ones).
  auto add_rock = [&](const Eigen::Vector2d& p, double r) {
    w.primitives.push_back({Primitive::Kind::kSphere,
                            Material::kRock,
                            {p.x(), p.y(), ground(p.x(), p.y()) + 0.2 * r},
                            {r, 0, 0},
                            0});
  };
  for (int k = 0; k < int(c.rocks_per_100m * L / 100); ++k) {
    const auto p = along(L * U(rng), (U(rng) < 0.5 ? -1 : 1) * (rw + 2 + 15 * U(rng)));
    add_rock(p, 0.3 + 0.8 * U(rng));
  }
  if (c.quarry.enabled) {
    const double qlen = c.quarry.approach_m * 2 + c.quarry.downhill_length_m +
                        c.quarry.floor_length_m + c.quarry.uphill_length_m;
    for (int k = 0; k < int(c.quarry.rocks_per_100m * qlen / 100); ++k) {
      const double s = c.quarry.start_s_m + qlen * U(rng);
      const auto p =
          along(s, (U(rng) < 0.5 ? -1 : 1) * (rw + 1.5 + (c.quarry.wall_offset_m - rw) * U(rng)));
      add_rock(p, 0.4 + 1.4 * U(rng));
    }
  }
  w.finalise();
  return w;
}

}  // namespace tiro::sim
