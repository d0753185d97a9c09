#include "figures.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tiro/core/geometry.hpp"

namespace tiro::cli {

bool run_figure_script(const std::vector<std::string>& args) {
  const std::string script = std::string(TIRO_SOURCE_DIR) + "/scripts/figures.py";
  if (!std::filesystem::exists(script)) {
    std::fprintf(stderr, "tiro: figures skipped: %s is not there (moved source tree?)\n",
                 script.c_str());
    return false;
  }
  std::string cmd = "/usr/bin/python3 '" + script + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) std::fprintf(stderr, "tiro: figure script failed (%d): %s\n", rc, cmd.c_str());
  return rc == 0;
}

void write_sim_pictures(const sim::Simulator& s, const std::string& dir, std::vector<int> scans) {
  namespace fs = std::filesystem;
  const fs::path pic = fs::path(dir) / "pictures";
  fs::create_directories(pic);
  {
    std::ofstream f(pic / "terrain.csv");
    f << "x,y,height_m,material\n";
    const auto& t = s.world().terrain;
    const int step = std::max(1, int(2.0 / t.cell_m()));
    for (int j = 0; j < t.ny(); j += step)
      for (int i = 0; i < t.nx(); i += step) {
        const auto p = t.node(i, j);
        f << p.x() << "," << p.y() << "," << t.height(p.x(), p.y()) << ","
          << int(t.material(p.x(), p.y())) << "\n";
      }
    std::ofstream o(pic / "objects.csv");
    o << "kind,x,y,radius_m,material\n";
    for (const auto& p : s.world().primitives)
      o << int(p.kind) << "," << p.center.x() << "," << p.center.y() << ","
        << (p.kind == sim::Primitive::Kind::kBox ? std::hypot(p.size.x(), p.size.y()) : p.size.x())
        << "," << int(p.material) << "\n";
  }
  const auto& gt = s.truth();
  {
    std::ofstream f(pic / "truth.csv");
    f << "t_s,x,y,z,roll_deg,pitch_deg,yaw_deg,speed_m_s\n";
    for (std::size_t k = 0; k < gt.t_s.size(); k += std::size_t(gt.rate_hz / 10)) {
      const Eigen::Vector3d rpy = roll_pitch_yaw(gt.orientation[k].toRotationMatrix());
      f << gt.t_s[k] << "," << gt.position[k].x() << "," << gt.position[k].y() << ","
        << gt.position[k].z() << "," << rad2deg(rpy.x()) << "," << rad2deg(rpy.y()) << ","
        << rad2deg(rpy.z()) << "," << gt.speed_m_s[k] << "\n";
    }
  }
  if (scans.empty() && s.num_scans() > 0) {
    // The steepest-pitch scan, plus the first moving scans and the middle of the run.
    int steep = 0;
    double best = -1;
    for (std::size_t i = 0; i < s.num_scans(); ++i) {
      const double p = std::abs(roll_pitch_yaw(gt.at(0.25 * i).linear()).y());
      if (p > best) best = p, steep = int(i);
    }
    scans = {int(std::min<std::size_t>(s.num_scans() - 1, 50)), int(s.num_scans() / 2), steep};
  }
  std::ofstream f(pic / "scans.csv");
  f << "scan,png,roll_deg,pitch_deg\n";
  for (int i : scans) {
    if (i < 0 || std::size_t(i) >= s.num_scans()) continue;
    const auto scan = s.scan(std::size_t(i));
    const Eigen::Vector3d rpy = roll_pitch_yaw(s.truth_at_us(scan.t_us).linear());
    f << i << "," << (fs::path(dir) / "navtech" / (std::to_string(scan.t_us) + ".png")).string()
      << "," << rad2deg(rpy.x()) << "," << rad2deg(rpy.y()) << "\n";
  }
  f.close();
  run_figure_script({"sim", pic.string()});
}

}  // namespace tiro::cli
