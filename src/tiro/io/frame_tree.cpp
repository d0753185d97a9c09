#include "tiro/io/frame_tree.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>

#include "tiro/io/error.hpp"

namespace tiro::io {
namespace {
constexpr double kMaxQuaternionNormError = 1e-3;
}  // namespace

FrameTree::FrameTree(std::vector<FrameTransform> edges) : edges_(std::move(edges)) {
  for (const auto& e : edges_) {
    adjacency_[e.from].push_back({e.to, e.T_from_to});
    adjacency_[e.to].push_back({e.from, e.T_from_to.inverse()});
  }
}

Eigen::Isometry3d FrameTree::lookup(const std::string& parent, const std::string& child) const {
  if (!has_frame(parent)) throw std::out_of_range("unknown frame '" + parent + "'");
  if (!has_frame(child)) throw std::out_of_range("unknown frame '" + child + "'");
  // Breadth-first search from parent, accumulating T_parent_node.
  std::map<std::string, Eigen::Isometry3d> reached{{parent, Eigen::Isometry3d::Identity()}};
  std::queue<std::string> open;
  open.push(parent);
  while (!open.empty()) {
    const std::string node = open.front();
    open.pop();
    if (node == child) return reached.at(node);
    for (const auto& [next, T_node_next] : adjacency_.at(node)) {
      if (reached.count(next)) continue;
      reached[next] = reached.at(node) * T_node_next;
      open.push(next);
    }
  }
  throw std::out_of_range("frames '" + parent + "' and '" + child + "' are not connected");
}

FrameTree read_transforms_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_array()) throw InputError(path, "expected a JSON list of transforms");
  std::vector<FrameTransform> edges;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    try {
      FrameTransform t;
      t.from = e.at("from").get<std::string>();
      t.to = e.at("to").get<std::string>();
      const auto& p = e.at("position");
      const auto& o = e.at("orientation");
      Eigen::Quaterniond q(o.at("w").get<double>(), o.at("x").get<double>(),
                           o.at("y").get<double>(), o.at("z").get<double>());
      const Eigen::Vector3d xyz(p.at("x").get<double>(), p.at("y").get<double>(),
                                p.at("z").get<double>());
      const std::string what = "entry " + std::to_string(i) + " (" + t.from + " -> " + t.to + ")";
      if (!q.coeffs().allFinite() || !xyz.allFinite())
        throw InputError(path, what + ": non-finite position or orientation");
      // Stored quaternions are unit to rounding (FoMo's are within 5e-7); one far from unit is
      // a corrupt or mistyped entry, and normalising it would silently make up a rotation.
      const double norm = q.norm();
      if (!std::isfinite(norm) || std::abs(norm - 1.0) > kMaxQuaternionNormError)
        throw InputError(path, what + ": quaternion norm " + std::to_string(norm) +
                                   " is not 1 (tolerance " +
                                   std::to_string(kMaxQuaternionNormError) + ")");
      t.T_from_to = Eigen::Translation3d(xyz) * q.normalized();
      edges.push_back(t);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(path, "entry " + std::to_string(i) + ": " + ex.what());
    }
  }
  return FrameTree(std::move(edges));
}

FrameTree as_stored(const FrameTree& tree) {
  std::vector<FrameTransform> edges = tree.edges();
  for (auto& e : edges)
    e.T_from_to = Eigen::Translation3d(e.T_from_to.translation()) *
                  Eigen::Quaterniond(e.T_from_to.rotation()).normalized();
  return FrameTree(std::move(edges));
}

void write_transforms_json(const std::string& path, const FrameTree& tree) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& e : tree.edges()) {
    const Eigen::Quaterniond q(e.T_from_to.rotation());
    const auto& t = e.T_from_to.translation();
    j.push_back({{"from", e.from},
                 {"to", e.to},
                 {"position", {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}}},
                 {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}});
  }
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot open for writing");
  out << j.dump(2) << "\n";
}

}  // namespace tiro::io
