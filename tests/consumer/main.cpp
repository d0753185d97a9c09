// Another project using an installed tiro: simulate 20 s, run the odometry, score it.
#include <cstdio>

#include "tiro/core/odometry.hpp"
#include "tiro/eval/metrics.hpp"
#include "tiro/io/odometry_config.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

int main() {
  auto cfg = tiro::sim::make_simulator_config("red", "summer", 3, "");
  cfg.max_duration_s = 20;
  const tiro::sim::Simulator sim(cfg);
  tiro::OdometryConfig odom_cfg;
  tiro::io::set_extrinsics(odom_cfg, sim.calibration());
  tiro::Odometry odom(odom_cfg);
  const auto imu = sim.imu();
  std::size_t next = 0;
  tiro::Trajectory est;
  for (std::size_t i = 0; i < sim.num_scans(); ++i) {
    const auto scan = sim.scan(i);
    while (next < imu.size() && imu[next].t_us <= scan.azimuth_t_us.back())
      odom.add_imu(imu[next++]);
    est.push_back(odom.add_scan(scan).pose);
  }
  tiro::eval::EvalOptions opt;
  opt.planar = true;
  opt.alignment = tiro::eval::Alignment::kFull;  // 20 s: the first quarter is the static start
  const auto r = tiro::eval::evaluate(*sim.ground_truth(), est, opt);
  std::printf("consumer: %zu scans, 2-D APE %.3f m\n", est.size(), r.ape_rmse_m);
  return est.size() == sim.num_scans() && r.ape_rmse_m < 1.0 ? 0 : 1;
}
