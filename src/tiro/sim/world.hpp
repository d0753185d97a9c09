// The simulated 3-D world: a heightfield terrain with a material per cell, plus primitives
// (buildings, trunks, crowns, rocks, cars, poles), and ray casting against all of it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace tiro::sim {

enum class Material : std::uint8_t {
  kAsphalt,
  kGravel,
  kForestFloor,
  kGrass,
  kRock,
  kSnow,
  kConcrete,
  kMetal,
  kWood,
  kFoliage,
  kCount
};

struct MaterialProps {
  double reflectivity;  ///< relative radar backscatter (concrete = 1)
  double transmission;  ///< fraction of power passing through (foliage > 0)
};
MaterialProps material_props(Material m);

/// Regular grid of heights (m) and ground materials; bilinear between nodes.
class Heightfield {
 public:
  Heightfield() = default;
  Heightfield(double x0, double y0, double cell_m, int nx, int ny);
  double height(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;
  Material material(double x, double y) const;
  /// World-fixed backscatter texture of the ground (log-normal, mean ~1): the speckle of a
  /// static distributed target is a property of the place, so ground returns repeat from scan
  /// to scan instead of forming a ring that moves with the vehicle.
  float texture(double x, double y) const;
  void fill_texture(std::uint64_t seed, double sigma);
  float& at(int i, int j) { return h_[j * nx_ + i]; }
  Material& material_at(int i, int j) { return mat_[j * nx_ + i]; }
  Eigen::Vector2d node(int i, int j) const { return {x0_ + i * cell_, y0_ + j * cell_}; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell_m() const { return cell_; }
  double max_height() const { return max_h_; }
  void update_max();
  bool contains(double x, double y) const;

 private:
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 0, ny_ = 0;
  double max_h_ = 0;
  std::vector<float> h_;
  std::vector<Material> mat_;
  std::vector<float> tex_;
};

struct Primitive {
  enum class Kind : std::uint8_t { kBox, kCylinder, kSphere } kind;
  Material material;
  Eigen::Vector3d center;  ///< box: centre of the base footprint at z = base; cylinder: base
                           ///< centre; sphere: centre
  Eigen::Vector3d size;  ///< box: half extents (x, y) and height (z); cylinder: radius, -, height;
                         ///< sphere: radius
  double yaw = 0;        ///< boxes only
};

struct RayHit {
  double range_m;
  Eigen::Vector3d normal;
  Material material;
  bool terrain = false;  ///< distributed (ground) return rather than an object
};

class World {
 public:
  Heightfield terrain;
  std::vector<Primitive> primitives;

  /// Builds the 2-D bucket grid over primitives; call after filling `primitives`.
  void finalise(double bucket_m = 4.0);
  /// All surface crossings along the ray up to max_range, nearest first, stopping at the first
  /// opaque one. Primitives buried under the terrain surface are not seen.
  void cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
            std::vector<RayHit>& hits) const;
  double top_height() const { return top_; }

 private:
  bool terrain_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_r,
                   RayHit& hit) const;
  double bucket_ = 4.0, bx0_ = 0, by0_ = 0;
  int bnx_ = 0, bny_ = 0;
  double top_ = 0;
  std::vector<std::vector<std::uint32_t>> buckets_;
};

}  // namespace tiro::sim
