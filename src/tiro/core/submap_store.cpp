#include "tiro/core/submap_store.hpp"

#include <algorithm>
#include <limits>

#include "tiro/core/geometry.hpp"

namespace tiro {

const PointIndex2D& Submap::search_index() {
  if (!index) index = std::make_unique<PointIndex2D>(grid.centroids());
  return *index;
}

bool SubmapStore::compatible(const Submap& s, const Eigen::Isometry3d& T, double radius_m,
                             bool check_tilt) const {
  if ((s.T_world_anchor.translation() - T.translation()).norm() > radius_m) return false;
  return !check_tilt ||
         tilt_between(s.T_world_anchor.linear(), T.linear()) < deg2rad(cfg_.theta_tilt_deg);
}

Submap* SubmapStore::lookup(const Eigen::Isometry3d& T, int current_id) {
  if (cfg_.sticky && current_id >= 0)
    for (auto& s : submaps_)
      if (s->id == current_id && compatible(*s, T, cfg_.r_submap_m, cfg_.tilt_proximity))
        return s.get();
  return closest(T, cfg_.r_submap_m, cfg_.tilt_proximity);
}

Submap* SubmapStore::lookup_fallback(const Eigen::Isometry3d& T) {
  return closest(T, cfg_.fallback_radius_m, false);
}

Submap* SubmapStore::lookup_nearest_tilt(const Eigen::Isometry3d& T) {
  return closest(T, cfg_.fallback_radius_m, false, true);
}

Submap* SubmapStore::closest(const Eigen::Isometry3d& T, double radius_m, bool check_tilt,
                             bool by_tilt) {
  Submap* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (auto& s : submaps_) {
    if (!compatible(*s, T, radius_m, check_tilt)) continue;
    const double d = by_tilt ? tilt_between(s->T_world_anchor.linear(), T.linear())
                             : (s->T_world_anchor.translation() - T.translation()).norm();
    if (d < best_d) {
      best_d = d;
      best = s.get();
    }
  }
  return best;
}

void SubmapStore::begin_checkpoint() {
  if (checkpoint_open()) return;
  checkpoint_first_id_ = next_id_;
  saved_.clear();
}

void SubmapStore::end_checkpoint() {
  checkpoint_first_id_ = -1;
  saved_.clear();
}

bool SubmapStore::roll_back(const Eigen::Isometry3d& T) {
  if (!checkpoint_open()) return false;
  const bool older_near = std::any_of(submaps_.begin(), submaps_.end(), [&](const auto& s) {
    return before_checkpoint(*s) && compatible(*s, T, cfg_.fallback_radius_m, false);
  });
  if (older_near) {
    submaps_.erase(std::remove_if(submaps_.begin(), submaps_.end(),
                                  [&](const auto& s) { return !before_checkpoint(*s); }),
                   submaps_.end());
    for (auto& saved : saved_)
      for (auto& s : submaps_)
        if (s->id == saved.id) {
          s->grid = std::move(saved.grid);
          s->scans = saved.scans;
          s->index.reset();
        }
  }
  end_checkpoint();
  return older_near;
}

int SubmapStore::insert(Submap* matched, const Eigen::Isometry3d& T,
                        const std::vector<Eigen::Vector3d>& pts) {
  // Tilt is always checked here: a scan taken at a different tilt sees different geometry, so it
  // starts its own submap even in the nearest-submap ablation (which only changes the lookup).
  Submap* target = (matched && compatible(*matched, T, cfg_.r_submap_m, true)) ? matched : nullptr;
  if (!target) {
    auto s = std::make_unique<Submap>();
    s->id = next_id_++;
    s->T_world_anchor = T;
    s->grid = VoxelGrid2D(voxel_m_);
    target = s.get();
    submaps_.push_back(std::move(s));
  }
  if (checkpoint_open() && before_checkpoint(*target) &&
      std::none_of(saved_.begin(), saved_.end(),
                   [&](const Saved& m) { return m.id == target->id; }))
    saved_.push_back({target->id, target->grid, target->scans});
  const Eigen::Isometry3d T_anchor_radar = target->T_world_anchor.inverse() * T;
  for (const auto& p : pts) target->grid.add((T_anchor_radar * p).head<2>());
  target->index.reset();
  ++target->scans;
  const int id = target->id;
  while (static_cast<int>(submaps_.size()) > cfg_.max_submaps) {
    auto far =
        std::max_element(submaps_.begin(), submaps_.end(), [&](const auto& a, const auto& b) {
          return (a->T_world_anchor.translation() - T.translation()).squaredNorm() <
                 (b->T_world_anchor.translation() - T.translation()).squaredNorm();
        });
    submaps_.erase(far);
  }
  return id;
}

}  // namespace tiro
