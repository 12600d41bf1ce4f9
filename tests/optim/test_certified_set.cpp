// The certified set and its frontier target (optim/certified_set.h, docs/math.md#cautious-mode),
// judged by re-evaluating the belief along the route the function returns.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/certified_set.h"

namespace riskplan {
namespace {

constexpr double kAlpha = 30.0;

// 8 m × 8 m, 0.05 m cells, optionally a wall x ∈ [wall_x, wall_x + 0.3] for y < wall_top.
World makeTestWorld(double wall_x = -1.0, double wall_top = 0.0, double wall_bottom = 0.0) {
  OccupancyGrid grid(Eigen::Vector2d::Zero(), 0.05, 160, 160);
  if (wall_x >= 0.0) {
    for (int ix = 0; ix < 160; ++ix) {
      for (int iy = 0; iy < 160; ++iy) {
        const Eigen::Vector2d c = Eigen::Vector2d(ix + 0.5, iy + 0.5) * 0.05;
        if (c.x() >= wall_x && c.x() <= wall_x + 0.3 && c.y() <= wall_top && c.y() >= wall_bottom) {
          grid.setOccupied(ix, iy, true);
        }
      }
    }
  }
  return makeWorld(grid);
}

struct Belief {
  std::shared_ptr<GaussianProcess> gp;
  std::shared_ptr<RiskCost> risk;
};

// s_f² = 400: CVaR_0.05 of the prior is 41.3 > α, unexplored space is not certified.
Belief cautiousBelief(double signal_variance = 400.0) {
  GpHyperparameters h;
  h.signal_variance = signal_variance;
  h.length_scale = 1.0;
  h.noise_variance = 0.5;
  Belief b;
  b.gp = std::make_shared<GaussianProcess>(h);
  RiskCostParameters p;
  p.metric = RiskMetricKind::kConditionalValueAtRisk;
  p.beta = 0.05;
  p.alpha = kAlpha;
  b.risk = std::make_shared<RiskCost>(b.gp, p);
  return b;
}

CertifiedSetSettings settings() {
  CertifiedSetSettings s;
  s.resolution_m = 0.1;
  s.clearance_m = 0.25;
  s.margin = 1.0;
  return s;
}

void addLine(GaussianProcess* gp, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
             double value, double spacing = 0.1) {
  const int n = static_cast<int>(std::ceil((to - from).norm() / spacing));
  for (int i = 0; i <= n; ++i) gp->addSample(from + (to - from) * (static_cast<double>(i) / n), value);
}

// Every point of the route, every 2 cm, is certified by the belief (or within a cell of the robot).
void expectRouteCertified(const FrontierTarget& t, const RiskCost& risk, const Eigen::Vector2d& robot) {
  ASSERT_GE(t.route.size(), 2u);
  EXPECT_TRUE(t.route.front().isApprox(robot));
  EXPECT_TRUE(t.route.back().isApprox(t.target));
  for (std::size_t i = 1; i < t.route.size(); ++i) {
    const Eigen::Vector2d a = t.route[i - 1], b = t.route[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
      if ((p - robot).norm() < 0.15) continue;
      EXPECT_LE(risk.risk(p), kAlpha) << "route point " << p.transpose();
    }
  }
}

TEST(CertifiedSet, WithoutReadingsNothingButTheRobotIsCertifiedAndTheVerdictIsNoProgress) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, Eigen::Vector2d(1, 1), Eigen::Vector2d(7, 7), settings());
  EXPECT_EQ(t.kind, FrontierTarget::Kind::kNoProgress);
  EXPECT_DOUBLE_EQ(t.certified_area_m2, 0.0);
  EXPECT_NE(t.reason.find("closer to the goal"), std::string::npos) << t.reason;
}

TEST(CertifiedSet, TargetIsTheFrontierPointNearestTheGoalAndTheRouteStaysCertified) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  const Eigen::Vector2d robot(3, 1);
  addLine(b.gp.get(), Eigen::Vector2d(1, 1), robot, 0.0);
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, robot, Eigen::Vector2d(7, 1), settings());
  ASSERT_EQ(t.kind, FrontierTarget::Kind::kFrontier) << t.reason;
  EXPECT_GT(t.target.x(), robot.x() + 0.2);  // ahead of the robot, toward the goal
  EXPECT_LT(t.target.x(), robot.x() + 2.0);  // but not far into unexplored space
  EXPECT_NEAR(t.target.y(), 1.0, 0.3);
  EXPECT_LT(t.target_cost_to_go_m, t.robot_cost_to_go_m);
  EXPECT_LE(b.risk->risk(t.target), kAlpha - settings().margin + 1e-9);
  EXPECT_GT(b.risk->risk(t.target + Eigen::Vector2d(0.3, 0)), kAlpha - settings().margin);
  EXPECT_GT(t.certified_area_m2, 1.0);
  expectRouteCertified(t, *b.risk, robot);
}

// Exhausted points (frontier points sensed without the set growing toward the goal, or targets
// no plan reached) are not targets again: the next target is another frontier point, and when
// every one is exhausted the verdict is no progress.
TEST(CertifiedSet, ExhaustedPointsAreSkippedUntilNoFrontierIsLeft) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  const Eigen::Vector2d robot(3, 1);
  addLine(b.gp.get(), Eigen::Vector2d(1, 1), robot, 0.0);
  const Eigen::Vector2d goal(7, 1);
  const FrontierTarget first = frontierTarget(world, *b.risk, kAlpha, robot, goal, settings());
  ASSERT_EQ(first.kind, FrontierTarget::Kind::kFrontier);
  const FrontierTarget second =
      frontierTarget(world, *b.risk, kAlpha, robot, goal, settings(), {first.target});
  ASSERT_NE(second.kind, FrontierTarget::Kind::kNoProgress) << second.reason;
  EXPECT_GT((second.target - first.target).norm(), settings().exhausted_radius_m);
  EXPECT_GE(second.target_cost_to_go_m, first.target_cost_to_go_m);
  expectRouteCertified(second, *b.risk, robot);
  std::vector<Eigen::Vector2d> everywhere;
  for (double x = 0.1; x < 8.0; x += 0.2) {
    for (double y = 0.1; y < 8.0; y += 0.2) everywhere.emplace_back(x, y);
  }
  const FrontierTarget none = frontierTarget(world, *b.risk, kAlpha, robot, goal, settings(), everywhere);
  EXPECT_EQ(none.kind, FrontierTarget::Kind::kNoProgress);
  EXPECT_NE(none.reason.find("every frontier point"), std::string::npos) << none.reason;
}

TEST(CertifiedSet, TheGoalInsideTheSetIsTheTarget) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  addLine(b.gp.get(), Eigen::Vector2d(1, 1), Eigen::Vector2d(6, 4), 0.0);
  const Eigen::Vector2d robot(2, 1.6);
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, robot, Eigen::Vector2d(5, 3.4), settings());
  ASSERT_EQ(t.kind, FrontierTarget::Kind::kGoal) << t.reason;
  EXPECT_TRUE(t.target.isApprox(Eigen::Vector2d(5, 3.4)));
  expectRouteCertified(t, *b.risk, robot);
}

// Readings of 40 across the way: known danger (μ + c_β σ_n > α − δ), which the cost-to-go
// routes round; the target is on the side of the set the detour leaves from.
TEST(CertifiedSet, KnownDangerIsRoutedRoundNotCertified) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  addLine(b.gp.get(), Eigen::Vector2d(1, 4), Eigen::Vector2d(3, 4), 0.0);
  addLine(b.gp.get(), Eigen::Vector2d(3.8, 2.5), Eigen::Vector2d(3.8, 5.5), 40.0);
  const CertifiedGrid grid = classifyCells(world, *b.risk, kAlpha, settings());
  const int ix = static_cast<int>(3.8 / 0.1), iy = static_cast<int>(4.0 / 0.1);
  EXPECT_EQ(grid.cells[ix + iy * grid.width], CellClass::kKnownDanger);
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, Eigen::Vector2d(3, 4), Eigen::Vector2d(7, 4), settings());
  ASSERT_NE(t.kind, FrontierTarget::Kind::kNoProgress) << t.reason;
  EXPECT_GT(t.robot_cost_to_go_m, 4.0 + 1.0);  // the straight 4 m is closed
  expectRouteCertified(t, *b.risk, Eigen::Vector2d(3, 4));
}

TEST(CertifiedSet, GoalWalledOffEndsWithNoProgress) {
  // A wall x ∈ [5, 5.3] over the whole height: the goal beyond it has no cost-to-go.
  const World world = makeTestWorld(5.0, 8.0, 0.0);
  const Belief b = cautiousBelief();
  addLine(b.gp.get(), Eigen::Vector2d(1, 4), Eigen::Vector2d(3, 4), 0.0);
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, Eigen::Vector2d(3, 4), Eigen::Vector2d(7, 4), settings());
  EXPECT_EQ(t.kind, FrontierTarget::Kind::kNoProgress);
  EXPECT_FALSE(std::isfinite(t.robot_cost_to_go_m));
  EXPECT_NE(t.reason.find("close every route"), std::string::npos) << t.reason;
}

// With a prior under α (optimistic) unexplored space is certified: the goal is the target.
TEST(CertifiedSet, AnOptimisticPriorCertifiesUnexploredSpace) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief(196.0);
  b.gp->addSample(Eigen::Vector2d(1, 1), 0.0);
  const FrontierTarget t =
      frontierTarget(world, *b.risk, kAlpha, Eigen::Vector2d(1, 1), Eigen::Vector2d(7, 7), settings());
  EXPECT_EQ(t.kind, FrontierTarget::Kind::kGoal);
}

TEST(CertifiedSet, BadSettingsAreRefused) {
  const World world = makeTestWorld();
  const Belief b = cautiousBelief();
  CertifiedSetSettings s = settings();
  s.resolution_m = 0.0;
  EXPECT_THROW(classifyCells(world, *b.risk, kAlpha, s), std::invalid_argument);
  s = settings();
  s.margin = -1.0;
  EXPECT_THROW(classifyCells(world, *b.risk, kAlpha, s), std::invalid_argument);
  EXPECT_THROW(frontierTarget(world, *b.risk, kAlpha, Eigen::Vector2d(NAN, 1), Eigen::Vector2d(7, 7),
                              settings()),
               std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
