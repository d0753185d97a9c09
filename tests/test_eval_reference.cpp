// The evaluator against numbers computed by implementations no one here wrote
// (KITTI devkit, fomo-sdk on evo): see ../shared/fixtures/eval/*/README.md.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_helpers.hpp"
#include "tiro/eval/metrics.hpp"
#include "tiro/io/trajectory_io.hpp"

using namespace tiro;

namespace {
Trajectory load(const std::string& rel, io::TrajectoryFormat f = io::TrajectoryFormat::kTum) {
  return io::read_trajectory(test::fixture(rel), f);
}
void expect_rel(double value, double reference, double rel_tol, const std::string& what) {
  EXPECT_LE(std::abs(value - reference), rel_tol * std::abs(reference))
      << what << ": " << value << " vs reference " << reference;
}
// KITTI files carry no stamps: associate by index, no alignment (the devkit's setting).
eval::EvalResult evaluate_kitti_00(const std::string& estimate) {
  eval::EvalOptions opt;
  opt.alignment = eval::Alignment::kNone;
  opt.associate_by_index = true;
  return eval::evaluate(load("eval/kitti/KITTI_00_gt.txt", io::TrajectoryFormat::kKitti),
                        load("eval/kitti/" + estimate, io::TrajectoryFormat::kKitti), opt);
}
}  // namespace

TEST(KittiDevkit, Orb00MatchesOfficialNumbers) {
  TIRO_NEED_FIXTURE("eval/kitti/KITTI_00_ORB.txt");
  const auto r = evaluate_kitti_00("KITTI_00_ORB.txt");
  EXPECT_EQ(r.kitti.segments, 3283);
  expect_rel(r.kitti.t_err_pct, 0.699734, 1e-4, "t_err");
  expect_rel(r.kitti.r_err_deg_per_100m, 0.253352, 3e-3, "r_err");
  const double t_ref[] = {1.009080, 0.874378, 0.780862, 0.718873,
                          0.655320, 0.571993, 0.492590, 0.415861};
  const double r_ref[] = {0.614279, 0.352647, 0.252834, 0.207223,
                          0.171179, 0.148582, 0.120451, 0.100014};
  ASSERT_EQ(r.kitti.per_length.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    expect_rel(r.kitti.per_length[i].t_err_pct, t_ref[i], 1e-4,
               "t_err @" + std::to_string(100 * (i + 1)));
    expect_rel(r.kitti.per_length[i].r_err_deg_per_100m, r_ref[i], 3e-3,
               "r_err @" + std::to_string(100 * (i + 1)));
  }
}

TEST(KittiDevkit, SptamScoresWithoutPublishedNumbers) {
  TIRO_NEED_FIXTURE("eval/kitti/KITTI_00_SPTAM.txt");
  const auto r = evaluate_kitti_00("KITTI_00_SPTAM.txt");
  EXPECT_EQ(r.kitti.segments, 3283);
  EXPECT_TRUE(std::isfinite(r.kitti.t_err_pct));
  EXPECT_GT(r.kitti.t_err_pct, 0.0);
}

struct FomoCase {
  std::string estimate, gt;
  eval::Alignment align;
  bool time_offset;
  double shift_s;
  int n_associated;
  double ape, rte100;
};

void PrintTo(const FomoCase& c, std::ostream* os) {
  *os << c.estimate << " (" << eval::to_string(c.align) << ")";
}

class FomoSdkReference : public ::testing::TestWithParam<FomoCase> {};

TEST_P(FomoSdkReference, MatchesPublishedNumbers) {
  TIRO_NEED_FIXTURE("eval/fomo/gt_yellow_2024-11-21-14-26.txt");
  const auto& c = GetParam();
  eval::EvalOptions opt;
  opt.alignment = c.align;
  opt.estimate_time_offset = c.time_offset;
  const auto r = eval::evaluate(load("eval/fomo/" + c.gt), load("eval/fomo/" + c.estimate), opt);
  EXPECT_NEAR(r.time_shift_s, c.shift_s, 1e-9);
  EXPECT_EQ(r.n_associated, c.n_associated);
  expect_rel(r.ape_rmse_m, c.ape, 1e-3, "APE");
  expect_rel(r.rte100_pct, c.rte100, 1e-3, "RTE(100)");
}

const std::string kNov = "yellow_2024-11-21-14-26_yellow_2024-11-21-14-26.txt";
const std::string kJan = "yellow_2025-01-29-16-08_yellow_2025-01-29-16-08.txt";
const std::string kGtNov = "gt_yellow_2024-11-21-14-26.txt";
const std::string kGtJan = "gt_yellow_2025-01-29-16-08.txt";
using A = eval::Alignment;
INSTANTIATE_TEST_SUITE_P(
    Fixtures, FomoSdkReference,
    ::testing::Values(FomoCase{kNov, kGtNov, A::kKabsch, true, 0.4, 3625, 9.712387, 4.395402},
                      FomoCase{kNov, kGtNov, A::kStart, true, 0.4, 3625, 7.359527, 3.848078},
                      FomoCase{kNov, kGtNov, A::kFull, true, 0.4, 3625, 4.639218, 3.739975},
                      FomoCase{kNov, kGtNov, A::kKabsch, false, 0.0, 3625, 9.806948, 4.481277},
                      FomoCase{kNov, kGtNov, A::kFull, false, 0.0, 3625, 4.756979, 3.840442},
                      FomoCase{kJan, kGtJan, A::kKabsch, true, -0.4, 12815, 33.184312, 5.112077},
                      FomoCase{kJan, kGtJan, A::kFull, true, -0.4, 12815, 6.809207, 3.652323},
                      FomoCase{kJan, kGtJan, A::kFull, false, 0.0, 12818, 6.930561, 3.995482}),
    [](const ::testing::TestParamInfo<FomoCase>& info) {
      return std::string(info.param.gt == kGtNov ? "Nov2024_" : "Jan2025_") +
             eval::to_string(info.param.align) +
             (info.param.time_offset ? "_with_time_offset" : "_no_time_offset");
    });

TEST(FomoSdkReferenceDetail, PerDeltaRmse) {
  TIRO_NEED_FIXTURE("eval/fomo/gt_yellow_2024-11-21-14-26.txt");
  eval::EvalOptions opt;
  opt.alignment = A::kFull;
  opt.estimate_time_offset = true;
  const auto r = eval::evaluate(load("eval/fomo/" + kGtNov), load("eval/fomo/" + kNov), opt);
  const double ref[] = {3.7400, 5.5359, 8.3455, 8.7024, 8.6147, 6.9790, 3.9801, 8.3316};
  ASSERT_EQ(r.rte.size(), 8u);
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(r.rte[i].rmse_m, ref[i], 6e-5) << "delta " << r.rte[i].delta_m;
}

TEST(FomoSdkReferenceDetail, CrossSessionEstimatesAndFailedLocalisationScore) {
  TIRO_NEED_FIXTURE("eval/fomo/gt_yellow_2024-11-21-14-26.txt");
  for (const auto& [est, gt] :
       {std::pair{"yellow_2024-11-21-14-26_yellow_2025-01-29-16-08.txt", kGtJan},
        std::pair{"yellow_2025-01-29-16-08_yellow_2024-11-21-14-26.txt", kGtNov}}) {
    for (auto align : {A::kKabsch, A::kStart, A::kFull}) {
      eval::EvalOptions opt;
      opt.alignment = align;
      opt.estimate_time_offset = true;
      const auto r =
          eval::evaluate(load("eval/fomo/" + gt), load("eval/fomo/" + std::string(est)), opt);
      EXPECT_GT(r.n_associated, 1000) << est;
      EXPECT_TRUE(std::isfinite(r.ape_rmse_m)) << est;
      EXPECT_TRUE(std::isfinite(r.rte100_pct)) << est;
    }
  }
  // The failed localisation is hundreds of metres off and must be reported as such, not hidden.
  eval::EvalOptions opt;
  const auto bad =
      eval::evaluate(load("eval/fomo/" + kGtJan),
                     load("eval/fomo/yellow_2024-11-21-14-26_yellow_2025-01-29-16-08.txt"), opt);
  EXPECT_GT(bad.ape_rmse_m, 100.0);
}

TEST(EvalUnits, ConsecutivePairsSkipTheFirstDelta) {
  // A straight 250 m path sampled every metre: ids where the path reaches 100 and 200 m give
  // a single pair (evo's all_pairs = False).
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= 250; ++i) p.emplace_back(i, 0, 0);
  const auto pairs = eval::consecutive_pairs_by_path(p, 100.0);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(100, 200));
}

TEST(EvalUnits, KnownDriftGivesKnownRte) {
  // Estimate stretched by 2 % along a straight line: every 100 m segment is 2 m off.
  Trajectory gt, est;
  for (int i = 0; i <= 1000; ++i) {
    StampedPose a, b;
    a.t_s = b.t_s = i;
    a.T_world_body.translation() << i, 0, 0;
    b.T_world_body.translation() << 1.02 * i, 0, 0;
    gt.push_back(a);
    est.push_back(b);
  }
  eval::EvalOptions opt;
  opt.alignment = A::kNone;
  const auto r = eval::evaluate(gt, est, opt);
  EXPECT_NEAR(r.rte100_pct, 2.0, 1e-9);
  EXPECT_NEAR(r.final_error_m, 20.0, 1e-9);
}

TEST(EvalUnits, PlanarAlignmentNeverMirrorsAStraightStart) {
  // 60 m straight, then a quarter turn to the left of radius 20 m. The estimate is the same run
  // with its start rotated by 30 deg and a small lateral wobble. In 2-D the kabsch fit on the
  // first (straight) quarter may only turn the run about z: a 3-D fit of points with z = 0 can
  // also roll it over its own line, which mirrors the turn to the right.
  Trajectory gt, est;
  const Eigen::AngleAxisd yaw30(0.5236, Eigen::Vector3d::UnitZ());
  for (int i = 0; i <= 200; ++i) {
    const double s = i * 0.5;
    Eigen::Vector3d p = s <= 60 ? Eigen::Vector3d(s, 0, 0)
                                : Eigen::Vector3d(60 + 20 * std::sin((s - 60) / 20),
                                                  20 - 20 * std::cos((s - 60) / 20), 0);
    StampedPose g;
    g.t_s = i * 0.25;
    g.T_world_body.translation() = p;
    gt.push_back(g);
    StampedPose e = g;
    e.T_world_body.translation() = yaw30 * (p + Eigen::Vector3d(0, 0.01 * std::sin(i), 0));
    est.push_back(e);
  }
  eval::EvalOptions o;
  o.alignment = eval::Alignment::kKabsch;
  o.planar = true;
  EXPECT_LT(eval::evaluate(gt, est, o).ape_rmse_m, 0.05);
  o.alignment = eval::Alignment::kFull;
  EXPECT_LT(eval::evaluate(gt, est, o).ape_rmse_m, 0.05);
}

TEST(EvalUnits, KabschAlignmentReportsTheTiltItApplied) {
  // A path that turns and climbs from its start, so that its first quarter fixes all three
  // axes; the estimate is the same path tilted by 2 deg about x. Kabsch takes the tilt out and
  // says so; without an alignment, or in 2-D (a rotation about z only), nothing is tilted.
  Trajectory gt, est;
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(2.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i <= 400; ++i) {
    const double a = 0.01 * i;
    StampedPose g;
    g.t_s = i;
    g.T_world_body.translation() << 30 * std::sin(a), 30 * (1 - std::cos(a)), 0.02 * i;
    StampedPose e = g;
    e.T_world_body.translation() = tilt * g.T_world_body.translation();
    e.T_world_body.linear() = tilt;
    gt.push_back(g);
    est.push_back(e);
  }
  eval::EvalOptions opt;
  const auto kabsch = eval::evaluate(gt, est, opt);
  EXPECT_NEAR(kabsch.alignment_tilt_deg, 2.0, 1e-6);
  EXPECT_LT(kabsch.ape_rmse_m, 1e-6);
  opt.alignment = A::kNone;
  const auto none = eval::evaluate(gt, est, opt);
  EXPECT_EQ(none.alignment_tilt_deg, 0.0);
  EXPECT_GT(none.ape_rmse_m, 0.1);
  opt.alignment = A::kKabsch;
  opt.planar = true;
  EXPECT_NEAR(eval::evaluate(gt, est, opt).alignment_tilt_deg, 0.0, 1e-9);
}
