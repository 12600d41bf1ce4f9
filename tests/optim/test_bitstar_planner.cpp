// BitStarPlanner as an OnlinePlanner: input checks, obstacle avoidance judged by the
// independent dense collision check, the constant-speed reference, reproducibility from the
// seed, the event-triggered replan cycle, failure handling, and 200+ replans in one process.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/optim/bitstar_planner.h"
#include "test_bitstar_fixtures.h"

namespace riskplan {
namespace {

using namespace bitstar_test;

constexpr double kTimeTolerance = 1e-9;   // s
constexpr double kSpeedTolerance = 1e-9;  // m/s
constexpr double kDenseCheckStep = 0.01;  // m
constexpr int kReplanPlanners = 20;
constexpr int kReplansPerPlanner = 10;
constexpr double kReadingAboveBound = 50.0;  // hazard units

// A wall x ∈ [4.5, 5.5], y ∈ [0, 8]: from (1, 1) to (9, 1) the robot must pass over its top.
World wallWorld() { return makeOpenWorld({RectangleObstacle{{5.0, 4.0}, {1.0, 8.0}, 0.0}}); }
const Eigen::Vector2d kWallGoal(9.0, 1.0);

std::shared_ptr<GaussianProcess> gpWithStartSample(const Eigen::Vector2d& start) {
  auto gp = std::make_shared<GaussianProcess>(experimentHyperparameters());
  gp->addSample(start, 0.0);
  return gp;
}

BitStarPlannerSettings cappedSettings(int iterations, std::uint32_t seed) {
  BitStarPlannerSettings s;
  s.budget_s = 10.0;  // the cap binds
  s.max_iterations = iterations;
  s.sampler.seed = seed;
  return s;
}

RobotState stateAt(double t, const Eigen::Vector2d& p) { return {t, p, Eigen::Vector2d::Zero()}; }

std::vector<Eigen::VectorXd> configurationsOf(const std::vector<ReferenceSample>& plan) {
  std::vector<Eigen::VectorXd> q;
  for (const ReferenceSample& s : plan) q.push_back(s.q);
  return q;
}

TEST(BitStarPlanner, RejectsUnsupportedRobotsAndBadInputs) {
  const World world = wallWorld();
  const RiskCost risk(gpWithStartSample(kStart), experimentRiskParameters());
  const RobotModel car(RobotType::kCar, {{0.2, {0.0, 0.0}}, {0.2, {0.4, 0.0}}});
  EXPECT_THROW(BitStarPlanner(world, car, risk, kGoal), std::invalid_argument);
  // Goal inside the wall, or so close to the border that the robot disc would leave the map.
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, {5.0, 4.0}), std::invalid_argument);
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, {9.9, 5.0}), std::invalid_argument);
  BitStarPlannerSettings bad;
  bad.trigger_beta = 0.05;  // = β
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, kGoal, bad), std::invalid_argument);
  bad = {};
  bad.budget_s = 0.0;
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, kGoal, bad), std::invalid_argument);
  bad = {};
  bad.max_iterations = -1;
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, kGoal, bad), std::invalid_argument);
  bad = {};
  bad.step_distance_m = 0.0;
  EXPECT_THROW(BitStarPlanner(world, pointRobot(), risk, kGoal, bad), std::invalid_argument);
  EXPECT_NO_THROW(BitStarPlanner(world, pointRobot(), risk, kGoal));
}

TEST(BitStarPlanner, TimeParameterisationIsDenseAtConstantSpeed) {
  const std::vector<Eigen::Vector2d> path = {{1.0, 1.0}, {4.0, 1.0}, {4.0, 1.0}, {4.3, 5.0}};
  constexpr double kSpeed = 0.8, kSpacing = 0.05, kT0 = 2.5;
  const std::vector<ReferenceSample> plan =
      BitStarPlanner::timeParameterise(path, kT0, kSpeed, kSpacing);
  ASSERT_GE(plan.size(), 3u);
  EXPECT_DOUBLE_EQ(plan.front().t, kT0);
  EXPECT_EQ(Eigen::Vector2d(plan.front().q), path.front());
  EXPECT_EQ(Eigen::Vector2d(plan.back().q), path.back());
  EXPECT_TRUE(plan.back().q_dot.isZero());
  const double length = polylineLength(path);
  EXPECT_NEAR(plan.back().t, kT0 + length / kSpeed, kTimeTolerance);
  bool has_corner = false;
  for (std::size_t i = 1; i < plan.size(); ++i) {
    const double ds = (plan[i].q - plan[i - 1].q).norm();
    const double dt = plan[i].t - plan[i - 1].t;
    ASSERT_GT(dt, 0.0);
    EXPECT_LE(ds, kSpacing + 1e-12);
    EXPECT_NEAR(ds / dt, kSpeed, kSpeedTolerance);
    if (i + 1 < plan.size()) {
      EXPECT_NEAR(plan[i].q_dot.norm(), kSpeed, kSpeedTolerance);
    }
    if ((plan[i].q - Eigen::Vector2d(4.0, 1.0)).norm() < 1e-12) has_corner = true;
  }
  EXPECT_TRUE(has_corner);  // the vertices are samples, so the polyline is followed exactly
}

TEST(BitStarPlanner, PlansAroundAnObstacleAndPassesTheDenseCheck) {
  const World world = wallWorld();
  const RiskCost risk(gpWithStartSample(kStart), experimentRiskParameters());
  BitStarPlanner planner(world, pointRobot(), risk, kWallGoal, cappedSettings(5000, 3));
  const PlanUpdate first = planner.start(stateAt(0.0, kStart));
  ASSERT_TRUE(first.replanned) << first.note;
  EXPECT_TRUE(first.plan_usable);
  EXPECT_TRUE(first.note.empty());
  EXPECT_FALSE(first.replan_trigger.has_value());
  EXPECT_GT(first.solver_iterations, 0);
  ASSERT_FALSE(first.plan.empty());
  EXPECT_DOUBLE_EQ(first.plan.front().t, 0.0);
  EXPECT_EQ(Eigen::Vector2d(first.plan.front().q), kStart);
  EXPECT_EQ(Eigen::Vector2d(first.plan.back().q), kWallGoal);

  const CollisionReport report = checkCollisions(
      world, pointRobot(), densifyPolyline(configurationsOf(first.plan), kDenseCheckStep));
  EXPECT_TRUE(report.collision_free);
  EXPECT_GT(report.min_clearance, 0.0);
  // It goes over the wall's top (y = 8), not through it.
  double highest = 0.0;
  for (const ReferenceSample& s : first.plan) highest = std::max(highest, s.q[1]);
  EXPECT_GT(highest, 8.0 + kRobotRadius);
}

TEST(BitStarPlanner, NextMoveEndsOneStepAlongThePlan) {
  BitStarPlannerSettings settings = cappedSettings(2000, 1);
  settings.speed_mps = 0.5;
  settings.step_distance_m = 0.25;
  const RiskCost risk(gpWithStartSample(kStart), experimentRiskParameters());
  BitStarPlanner planner(makeOpenWorld(), pointRobot(), risk, kGoal, settings);
  const PlanUpdate first = planner.start(stateAt(1.0, kStart));
  ASSERT_TRUE(first.replanned) << first.note;
  EXPECT_NEAR(planner.nextMoveEndTime(stateAt(1.0, kStart)), 1.5, kTimeTolerance);
  const double t_end = first.plan.back().t;
  EXPECT_NEAR(planner.nextMoveEndTime(stateAt(t_end - 0.1, kGoal)), t_end, kTimeTolerance);
}

TEST(BitStarPlanner, SameSeedSamePathWhateverElseTheProcessCreated) {
  // The GP has seen the source on the diagonal, so the path has to bend: BIT*'s samples matter.
  const auto gp = gpFromGrid(hiddenSourceHazard(), 3.0, 7.0, 0.5);
  const RiskCost risk(gp, experimentRiskParameters());
  const World world = makeOpenWorld();
  BitStarPlanner a(world, pointRobot(), risk, kGoal, cappedSettings(3000, 5));
  const BitStarSolution a1 = a.solve(kStart);
  const BitStarSolution a2 = a.solve({2.0, 1.0});
  // Another planner with another seed solves in between (drawing from OMPL's global RNG).
  BitStarPlanner other(world, pointRobot(), risk, kGoal, cappedSettings(3000, 6));
  const BitStarSolution o1 = other.solve(kStart);
  BitStarPlanner b(world, pointRobot(), risk, kGoal, cappedSettings(3000, 5));
  const BitStarSolution b1 = b.solve(kStart);
  const BitStarSolution b2 = b.solve({2.0, 1.0});

  ASSERT_TRUE(a1.solved && a2.solved && b1.solved && b2.solved && o1.solved);
  EXPECT_EQ(a1.iterations, 3000);
  EXPECT_EQ(a1.path, b1.path);  // bit-identical vertices
  EXPECT_EQ(a1.cost, b1.cost);
  EXPECT_EQ(a2.path, b2.path);
  EXPECT_NE(a1.path, o1.path);  // the seed matters
  EXPECT_NE(a1.path, a2.path);
}

TEST(BitStarPlanner, KeepsThePlanUntilASampleRevealsHazardOnIt) {
  auto gp = gpWithStartSample(kStart);
  const RiskCost risk(gp, experimentRiskParameters());
  BitStarPlanner planner(makeOpenWorld(), pointRobot(), risk, kGoal, cappedSettings(3000, 2));
  const PlanUpdate first = planner.start(stateAt(0.0, kStart));
  ASSERT_TRUE(first.replanned) << first.note;
  // Under the prior the shortest path is optimal: the plan is the straight line.
  EXPECT_EQ(first.plan.size(),
            BitStarPlanner::timeParameterise({kStart, kGoal}, 0.0, 1.0, 0.05).size());

  // Move one step; a reading that matches the belief (0 near the start) does not trigger.
  const double t1 = planner.nextMoveEndTime(stateAt(0.0, kStart));
  const Eigen::Vector2d p1 = sampleReference(planner.plan(), t1).q;
  gp->addSample(p1, 0.5);
  const PlanUpdate kept = planner.update(stateAt(t1, p1));
  EXPECT_FALSE(kept.replan_trigger.has_value());
  EXPECT_FALSE(kept.replanned);
  EXPECT_TRUE(kept.plan_usable);
  EXPECT_EQ(kept.plan.size(), first.plan.size());

  // A reading of 90 just ahead on the plan triggers a replan that leaves the line.
  const Eigen::Vector2d hazard = sampleReference(planner.plan(), t1 + 1.5).q;
  gp->addSample(hazard, 90.0);
  const PlanUpdate changed = planner.update(stateAt(t1, p1));
  EXPECT_TRUE(changed.replan_trigger.has_value());
  ASSERT_TRUE(changed.replanned) << changed.note;
  EXPECT_TRUE(changed.note.empty());
  EXPECT_TRUE(changed.plan_usable);
  ASSERT_TRUE(changed.replan_trigger.has_value());
  EXPECT_LT((*changed.replan_trigger - hazard).norm(), 1.5);
  EXPECT_DOUBLE_EQ(changed.plan.front().t, t1);
  EXPECT_EQ(Eigen::Vector2d(changed.plan.front().q), p1);
  EXPECT_EQ(Eigen::Vector2d(changed.plan.back().q), kGoal);
  double closest = 1e9;
  for (const ReferenceSample& s : changed.plan) closest = std::min(closest, (s.q - hazard).norm());
  EXPECT_GT(closest, 0.5);
  EXPECT_LT(planner.planCost(), planner.integral().pathCost({p1, kGoal}));
  // The new plan's snapshot is under the new GP: no immediate re-fire.
  EXPECT_FALSE(planner.update(stateAt(t1, p1)).replan_trigger.has_value());
}

TEST(BitStarPlanner, FailedPlansAreReportedAndTheOldPlanKept) {
  const World world = wallWorld();
  auto gp = gpWithStartSample(kStart);
  const RiskCost risk(gp, experimentRiskParameters());
  {
    // Behind a wall, one BIT* iteration cannot reach the goal.
    BitStarPlanner starved(world, pointRobot(), risk, kWallGoal, cappedSettings(1, 1));
    const PlanUpdate first = starved.start(stateAt(0.0, kStart));
    EXPECT_FALSE(first.replanned);
    EXPECT_FALSE(first.plan_usable);
    EXPECT_TRUE(first.plan.empty());
    EXPECT_NE(first.note.find("first plan failed"), std::string::npos) << first.note;
  }
  BitStarPlanner planner(world, pointRobot(), risk, kWallGoal, cappedSettings(5000, 1));
  const PlanUpdate first = planner.start(stateAt(0.0, kStart));
  ASSERT_TRUE(first.replanned) << first.note;
  // Hazard on the plan fires the trigger, but the robot reports a position inside the wall:
  // no valid start, so the old plan stays.
  gp->addSample(sampleReference(first.plan, 2.0).q, 90.0);
  const PlanUpdate failed = planner.update(stateAt(0.5, {5.0, 4.0}));
  EXPECT_TRUE(failed.replan_trigger.has_value());
  EXPECT_FALSE(failed.replanned);
  EXPECT_TRUE(failed.plan_usable);
  EXPECT_NE(failed.note.find("replan failed"), std::string::npos) << failed.note;
  ASSERT_EQ(failed.plan.size(), first.plan.size());
  EXPECT_EQ(failed.plan.back().t, first.plan.back().t);
}

TEST(BitStarPlanner, HundredsOfReplansInOneProcess) {
  int replans = 0;
  for (int p = 0; p < kReplanPlanners; ++p) {
    auto gp = gpWithStartSample(kStart);
    const RiskCost risk(gp, experimentRiskParameters());
    BitStarPlannerSettings settings = cappedSettings(300, 100 + p);
    BitStarPlanner planner(makeOpenWorld(), pointRobot(), risk, kGoal, settings);
    RobotState state = stateAt(0.0, kStart);
    ASSERT_TRUE(planner.start(state).replanned);
    for (int k = 0; k < kReplansPerPlanner; ++k) {
      const double t = planner.nextMoveEndTime(state);
      state = stateAt(t, sampleReference(planner.plan(), t).q);
      // A reading 1 m ahead, well above the trigger's bound there (a capped replan may keep
      // the plan near earlier readings, where the bound is already high).
      const auto ahead =
          std::lower_bound(planner.plan().begin(), planner.plan().end(), t + 1.0,
                           [](const ReferenceSample& r, double time) { return r.t < time; });
      ASSERT_NE(ahead, planner.plan().end());
      const auto index = static_cast<std::size_t>(ahead - planner.plan().begin());
      gp->addSample(ahead->q, planner.trigger().bounds()[index] + kReadingAboveBound);
      const PlanUpdate update = planner.update(state);
      ASSERT_TRUE(update.replan_trigger.has_value()) << "planner " << p << " step " << k;
      ASSERT_TRUE(update.replanned) << update.note;
      ASSERT_TRUE(update.plan_usable);
      ASSERT_EQ(Eigen::Vector2d(update.plan.front().q), Eigen::Vector2d(state.q));
      ++replans;
    }
    EXPECT_EQ(planner.numSolves(), kReplansPerPlanner + 1);
  }
  EXPECT_GE(replans, 200);
}

// Where the straight segment to the goal is clear and f = 1 along it, it is the optimum (no
// path costs less than its length). Many solves from such starts, with either objective, each
// return that segment at its length. OMPL 1.5's BIT* segfaults on some of them (it prunes the
// start and goal of a trivial solution); episode 14 of point_small's bitstar variant did.
TEST(BitStarPlanner, SolvesWhoseStraightSegmentIsOptimalReturnItEveryTime) {
  // s_f² = 100: the prior's CVaR (≈ 20.6) is under α everywhere, so f = 1 in the whole world.
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{100.0, 1.0, kNoiseVariance});
  const RiskCost risk(gp, experimentRiskParameters());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(0.5, 9.5);
  for (const BitStarObjective objective :
       {BitStarObjective::kRiskLineIntegral, BitStarObjective::kPathLength}) {
    BitStarPlannerSettings settings = cappedSettings(300, 11);
    settings.objective = objective;
    BitStarPlanner planner(makeOpenWorld(), pointRobot(), risk, kGoal, settings);
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector2d from(coordinate(random), coordinate(random));
      const BitStarSolution solution = planner.solve(from);
      ASSERT_TRUE(solution.solved) << solution.message;
      ASSERT_EQ(solution.path.size(), 2u);
      EXPECT_EQ(solution.path.front(), from);
      EXPECT_EQ(solution.path.back(), kGoal);
      EXPECT_NEAR(solution.cost, (kGoal - from).norm(), 1e-9 * (kGoal - from).norm());
    }
  }
}

}  // namespace
}  // namespace riskplan
