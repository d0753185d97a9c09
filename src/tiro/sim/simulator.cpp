#include "tiro/sim/simulator.hpp"

#include <cmath>
#include <numbers>

#include "tiro/io/fomo_session.hpp"
#include "tiro/io/trajectory_io.hpp"

namespace tiro::sim {

io::FrameTree simulated_calibration() {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  const double pi = std::numbers::pi;
  std::vector<io::FrameTransform> e;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = AngleAxisd(pi, Vector3d::UnitZ()).toRotationMatrix();
  e.push_back({"base_link", "robosense", T});
  T = Eigen::Isometry3d::Identity();
  T.translation() << 0.91963703, 0.00716211, 0.121;
  T.linear() = AngleAxisd(pi, Vector3d::UnitX()).toRotationMatrix() *
               AngleAxisd(0.0087, Vector3d::UnitZ()).toRotationMatrix();
  e.push_back({"robosense", "navtech", T});
  T = Eigen::Isometry3d::Identity();
  T.translation() << -0.15, 0.40, -0.55;
  T.linear() = (AngleAxisd(pi / 2, Vector3d::UnitZ()) * AngleAxisd(0.02, Vector3d::UnitX()) *
                AngleAxisd(-0.015, Vector3d::UnitY()))
                   .toRotationMatrix();
  e.push_back({"robosense", "vectornav", T});
  T = Eigen::Isometry3d::Identity();
  T.translation() << 0, 0, -1.114;
  e.push_back({"base_link", "footprint", T});
  return io::FrameTree(e);
}

Simulator::Simulator(SimulatorConfig cfg) : cfg_(std::move(cfg)) {
  path_ = make_path(cfg_.scenario);
  world_ = make_world(cfg_.scenario, path_);
  gt_ = simulate_vehicle(cfg_.scenario, path_, world_, cfg_.imu_rate_hz);
  std::size_t keep = gt_.t_s.size();
  if (cfg_.max_duration_s > 0 && gt_.duration_s() > cfg_.max_duration_s)
    keep = std::size_t(cfg_.max_duration_s * gt_.rate_hz) + 1;
  if (cfg_.max_distance_m > 0) {
    double driven_m = 0;
    for (std::size_t k = 1; k < keep; ++k) {
      driven_m += (gt_.position[k] - gt_.position[k - 1]).head<2>().norm();
      if (driven_m >= cfg_.max_distance_m) {
        keep = k + 1;
        break;
      }
    }
  }
  if (keep < gt_.t_s.size()) {
    gt_.t_s.resize(keep);
    gt_.position.resize(keep);
    gt_.orientation.resize(keep);
    gt_.speed_m_s.resize(keep);
  }
  calib_ = simulated_calibration();
  T_base_radar_ = calib_.lookup("base_link", "navtech");
  imu_ = simulate_imu(gt_, calib_.lookup("base_link", "vectornav"), cfg_.imu, cfg_.scenario.seed,
                      cfg_.start_time_us);
  radar_ = std::make_unique<RadarRenderer>(world_, cfg_.radar, cfg_.scenario.seed);
  scan_period_s_ = 1.0 / cfg_.radar.rotation_hz;
  // Every sweep must end inside the ground truth.
  num_scans_ =
      std::size_t(std::max(0.0, std::floor((gt_.duration_s() - scan_period_s_) / scan_period_s_)));
}

std::string Simulator::name() const {
  return "sim_" + cfg_.scenario.name + "_" + to_string(cfg_.scenario.season) + "_seed" +
         std::to_string(cfg_.scenario.seed);
}

PolarScan Simulator::scan(std::size_t i) const {
  return radar_->render(gt_, T_base_radar_, scan_start_s(i), cfg_.start_time_us, i);
}

Eigen::Isometry3d Simulator::truth_at_us(std::int64_t t_us) const {
  return gt_.at(double(t_us - cfg_.start_time_us) * 1e-6);
}

std::optional<Trajectory> Simulator::ground_truth() const {
  Trajectory t;
  const double step = 1.0 / 50.0;
  for (double s = 0; s <= gt_.duration_s() + 1e-9; s += step)
    t.push_back({double(cfg_.start_time_us) * 1e-6 + s, gt_.at(s)});
  return t;
}

void Simulator::write_session(const std::string& dir,
                              const std::function<void(std::size_t, std::size_t)>& progress) const {
  io::FomoSessionWriter w(dir, /*png_compression_level=*/1);
  w.write_calibration(calib_);
  w.write_imu(imu_);
  Trajectory gt10;
  for (double s = 0; s <= gt_.duration_s() + 1e-9; s += 0.1)
    gt10.push_back({double(cfg_.start_time_us) * 1e-6 + s, gt_.at(s)});
  w.write_ground_truth(gt10);
  io::write_trajectory(dir + "/gt_6dof.txt", *ground_truth(), io::TrajectoryFormat::kTum);
  for (std::size_t i = 0; i < num_scans_; ++i) {
    w.write_scan(scan(i));
    if (progress) progress(i + 1, num_scans_);
  }
}

}  // namespace tiro::sim
