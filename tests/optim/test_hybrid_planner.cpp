// The hybrid planner's candidates, judged independently of the planner: their winding about a
// known hazard (swept angle), the true hazard along the plan it adopts, the dense collision
// check; and its contract with the safety supervisor (records, repair, determinism).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/hybrid_planner.h"
#include "riskplan/optim/plan_check.h"
#include "winding.h"

namespace riskplan {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAlpha = 30.0;

std::shared_ptr<const World> freeWorld() {
  return std::make_shared<const World>(
      makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
}

RobotModel pointRobot() { return RobotModel(RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}}); }

// One source on the straight start–goal line, peak 80 at (5, 5).
HazardField sourceOnTheLine() {
  HazardSource s;
  s.gain = 80.0;
  s.centre = Eigen::Vector2d(5.0, 5.0);
  s.width_x = s.width_y = 0.8;
  s.orbit_radius = 0.0;
  return HazardField({s});
}

// A belief that has seen the source: readings on a 0.4 m lattice within 2 m of its peak.
std::shared_ptr<GaussianProcess> beliefOf(const HazardField& hazard) {
  GpHyperparameters h;
  h.signal_variance = 196.0;  // prior CVaR_0.05 of unexplored space: 28.9 < α
  h.length_scale = 1.0;
  h.noise_variance = 0.05;
  auto gp = std::make_shared<GaussianProcess>(h);
  for (double x = 3.0; x <= 7.0 + 1e-9; x += 0.4) {
    for (double y = 3.0; y <= 7.0 + 1e-9; y += 0.4) {
      const Eigen::Vector2d p(x, y);
      if ((p - Eigen::Vector2d(5.0, 5.0)).norm() <= 2.0) gp->addSample(p, hazard.value(p));
    }
  }
  return gp;
}

struct Fixture {
  std::shared_ptr<const World> world = freeWorld();
  HazardField hazard = sourceOnTheLine();
  std::shared_ptr<GaussianProcess> gp = beliefOf(hazard);
  std::shared_ptr<const RiskCost> check_risk;
  std::shared_ptr<const RiskCost> planning_risk;
  std::shared_ptr<const PlanCheck> check;

  Fixture() {
    RiskCostParameters p;
    p.alpha = kAlpha;
    check_risk = std::make_shared<const RiskCost>(gp, p);
    p.alpha = 29.9;  // α_plan
    planning_risk = std::make_shared<const RiskCost>(gp, p);
    PlanCheckSettings c;
    c.alpha = kAlpha;
    check = std::make_shared<const PlanCheck>(world, pointRobot(), c, check_risk);
  }

  HybridPlannerSettings settings() const {
    HybridPlannerSettings s;
    s.local.optimizer.num_intervals = 50;
    s.local.optimizer.total_time_s = 12.0;
    s.local.nominal_speed_mps = 0.8;
    s.search.time_budget_s = 60.0;  // never binds: outcomes must not depend on timing
    return s;
  }

  HybridPlanner planner() const {
    return HybridPlanner(world, pointRobot(), settings(), planning_risk, Eigen::Vector2d(9.0, 5.0),
                         check);
  }
};

RobotState at(double x, double y) { return {0.0, Eigen::Vector2d(x, y), Eigen::Vector2d::Zero()}; }

// Angle swept about c by the trajectory's densified positions, rad.
double sweptAngle(const Trajectory& t, const Eigen::Vector2d& c) {
  const Trajectory dense = densify(t, 10);
  std::vector<Eigen::Vector2d> polyline;
  for (int i = 0; i < dense.numStates(); ++i) polyline.push_back(dense.q(i).head<2>());
  return testing::sweptAngle(polyline, c);
}

double maxTrueHazard(const HazardField& hazard, const std::vector<ReferenceSample>& plan) {
  double worst = 0.0;
  for (const ReferenceSample& s : plan) worst = std::max(worst, hazard.value(s.q.head<2>()));
  return worst;
}

TEST(HybridPlanner, CandidatesGoRoundAKnownHazardOnEitherSide) {
  Fixture f;
  HybridPlanner planner = f.planner();
  const PlanUpdate first = planner.start(at(1.0, 5.0));
  ASSERT_TRUE(first.global_search.has_value());
  EXPECT_EQ(first.global_search->trigger, "start");

  // Judged by the optimised trajectories' winding about the peak, not by the signatures.
  int above = 0, below = 0;
  for (const HybridPlanner::Candidate& c : planner.lastCandidates()) {
    if (!c.passed) continue;
    const double swept = sweptAngle(c.result.trajectory, Eigen::Vector2d(5.0, 5.0));
    EXPECT_GT(std::abs(swept), 0.5 * kPi) << "a candidate that does not go round the source";
    (swept < 0.0 ? above : below) += 1;  // clockwise about the peak = passing above it
  }
  EXPECT_GE(above, 1);
  EXPECT_GE(below, 1);
  // The signatures of the classes really differ.
  const std::vector<HybridPlanner::Candidate>& c = planner.lastCandidates();
  ASSERT_GE(c.size(), 2u);
  EXPECT_NE(c[0].signature, c[1].signature);
}

TEST(HybridPlanner, FirstPlanAvoidsTheKnownHazardOnTheTruth) {
  Fixture f;
  HybridPlanner planner = f.planner();
  const PlanUpdate first = planner.start(at(1.0, 5.0));
  ASSERT_TRUE(first.plan_usable) << first.note;
  ASSERT_FALSE(first.plan.empty());
  // Independent checks: the true hazard along the plan, and the dense collision check.
  EXPECT_LE(maxTrueHazard(f.hazard, first.plan), kAlpha);
  std::vector<Eigen::VectorXd> positions;
  for (const ReferenceSample& s : first.plan) positions.push_back(s.q);
  const CollisionReport collisions = checkCollisions(*f.world, pointRobot(), positions);
  EXPECT_TRUE(collisions.collision_free);
  EXPECT_TRUE(collisions.inside_bounds);
  EXPECT_NEAR(first.plan.back().q[0], 9.0, 1e-9);
  EXPECT_NEAR(first.plan.back().q[1], 5.0, 1e-9);
}

TEST(HybridPlanner, RepairFromAStateOffThePlanUsesTheGlobalSearch) {
  Fixture f;
  HybridPlanner planner = f.planner();
  ASSERT_TRUE(planner.start(at(1.0, 5.0)).plan_usable);
  // The robot stands at rest just before the source (it stopped there): a fresh plan.
  RobotState stopped = at(2.8, 5.0);
  stopped.t = 3.0;
  const PlanUpdate repaired = planner.repair(stopped, [&](const std::vector<ReferenceSample>& plan) {
    return f.check->check(plan, stopped.t, stopped.t + 0.24).accepted;
  });
  ASSERT_TRUE(repaired.global_search.has_value());
  EXPECT_EQ(repaired.global_search->trigger, "rejected");
  ASSERT_TRUE(repaired.plan_usable) << repaired.note;
  EXPECT_LE(maxTrueHazard(f.hazard, repaired.plan), kAlpha);
  EXPECT_NEAR(repaired.plan.front().t, 3.0, 1e-9);
  EXPECT_NEAR(repaired.plan.front().q[0], 2.8, 1e-9);
}

TEST(HybridPlanner, SameInputsGiveTheSamePlan) {
  Fixture f;
  HybridPlanner a = f.planner();
  HybridPlanner b = f.planner();
  const PlanUpdate pa = a.start(at(1.0, 5.0));
  const PlanUpdate pb = b.start(at(1.0, 5.0));
  ASSERT_EQ(pa.plan.size(), pb.plan.size());
  for (std::size_t i = 0; i < pa.plan.size(); ++i) {
    ASSERT_EQ(pa.plan[i].t, pb.plan[i].t);
    ASSERT_EQ(pa.plan[i].q, pb.plan[i].q);
  }
  EXPECT_EQ(pa.global_search->winner, pb.global_search->winner);
}

TEST(HybridPlanner, RejectsBadSettings) {
  Fixture f;
  HybridPlannerSettings s = f.settings();
  s.switch_ratio = 1.5;
  EXPECT_THROW(HybridPlanner(f.world, pointRobot(), s, f.planning_risk, Eigen::Vector2d(9, 5), f.check),
               std::invalid_argument);
  EXPECT_THROW(HybridPlanner(f.world, pointRobot(), f.settings(), nullptr, Eigen::Vector2d(9, 5),
                             f.check),
               std::invalid_argument);
  EXPECT_THROW(HybridPlanner(f.world, pointRobot(), f.settings(), f.planning_risk,
                             Eigen::Vector2d(9, 5), nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
