// Risk-aware iGPMP2's replanning contract: traversed states are held bit-identical, a replan
// of a converged plan under an unchanged GP is a no-op, the GP updates reach the risk factor,
// and a replan that cannot be made collision-free is rejected, never reported as usable.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/dense_check.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/optim/trajectory.h"

namespace riskplan {
namespace {

constexpr double kConvergedTolerance = 2e-3;  // m, m/s: LM stops at a relative cost change

std::shared_ptr<const World> centralObstacleWorld() {
  ObstacleSet obstacles;
  obstacles.circles.push_back({Eigen::Vector2d(5.0, 5.0), 1.5});
  return std::make_shared<const World>(
      makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200)));
}

RobotState stateAt(const Trajectory& plan, int i) {
  const int d = plan.configurationDim();
  return {plan.time(i), plan.x(i).head(d), plan.x(i).tail(d)};
}

IncrementalPlannerSettings referenceSettings() {
  IncrementalPlannerSettings settings;
  settings.optimizer.num_intervals = 49;
  settings.optimizer.total_time_s = 10.0;
  return settings;
}

TEST(IncrementalPlanner, HeldStatesAreBitIdenticalAfterEveryReplan) {
  IncrementalGpmp2Planner planner(centralObstacleWorld(),
                                  RobotModel(RobotType::kPoint, {BodySphere{0.2, {0, 0}}}),
                                  referenceSettings(), nullptr, Eigen::Vector2d(9, 9));
  const PlanUpdate first = planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()});
  ASSERT_TRUE(first.plan_usable) << first.note;

  std::vector<std::vector<double>> held;  // what we wrote as executed, per step
  for (int k = 1; k <= 12; ++k) {
    RobotState executed = stateAt(planner.trajectory(), k);
    executed.q[0] += 0.02 * std::sin(k);  // the robot is never exactly on the plan
    executed.q[1] -= 0.02 * std::cos(k);
    const PlanUpdate update = planner.update(executed);
    EXPECT_TRUE(update.replanned);
    EXPECT_TRUE(update.plan_usable) << update.note;
    held.push_back({executed.q[0], executed.q[1], executed.q_dot[0], executed.q_dot[1]});
    for (int i = 1; i <= k; ++i) {
      ASSERT_EQ(std::memcmp(planner.trajectory().state(i), held[i - 1].data(), 4 * sizeof(double)),
                0)
          << "held state " << i << " changed at step " << k;
    }
    EXPECT_EQ(std::memcmp(planner.trajectory().state(0), first.plan.front().q.data(),
                          2 * sizeof(double)),
              0);
  }
  // The goal is held too.
  const Trajectory& plan = planner.trajectory();
  EXPECT_EQ(plan.q(plan.numIntervals())[0], 9.0);
  EXPECT_EQ(plan.q(plan.numIntervals())[1], 9.0);
}

TEST(IncrementalPlanner, ReplanOfAConvergedPlanWithAnUnchangedGpChangesNothing) {
  IncrementalGpmp2Planner planner(centralObstacleWorld(),
                                  RobotModel(RobotType::kPoint, {BodySphere{0.2, {0, 0}}}),
                                  referenceSettings(), nullptr, Eigen::Vector2d(9, 9));
  ASSERT_TRUE(planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()}).plan_usable);
  const Trajectory before = planner.trajectory();
  // Executed exactly as planned: the optimum of the remaining problem is the old plan.
  ASSERT_TRUE(planner.update(stateAt(before, 1)).plan_usable);
  const Trajectory& after = planner.trajectory();
  for (int i = 0; i <= before.numIntervals(); ++i) {
    for (int j = 0; j < before.stateDim(); ++j) {
      ASSERT_NEAR(after.state(i)[j], before.state(i)[j], kConvergedTolerance) << i << "," << j;
    }
  }
}

TEST(IncrementalPlanner, ReachesTheGoalCollisionFreeWhenStepped) {
  const auto world = centralObstacleWorld();
  const RobotModel robot(RobotType::kPoint, {BodySphere{0.2, {0, 0}}});
  IncrementalGpmp2Planner planner(world, robot, referenceSettings(), nullptr, Eigen::Vector2d(9, 9));
  PlanUpdate update = planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()});
  std::vector<Eigen::VectorXd> executed;
  for (int k = 1; k <= 49; ++k) {
    const RobotState s = stateAt(planner.trajectory(), k);
    executed.push_back(s.q);
    update = planner.update(s);
    ASSERT_TRUE(update.plan_usable) << "step " << k << ": " << update.note;
  }
  EXPECT_NEAR(executed.back()[0], 9.0, 1e-9);
  // Independent check of what was executed, densely.
  const CollisionReport report = checkCollisions(*world, robot, densifyPolyline(executed, 0.02));
  EXPECT_TRUE(report.collision_free);
}

TEST(IncrementalPlanner, ReplanThatCannotBeCollisionFreeIsRejectedNotReported) {
  IncrementalGpmp2Planner planner(centralObstacleWorld(),
                                  RobotModel(RobotType::kPoint, {BodySphere{0.2, {0, 0}}}),
                                  referenceSettings(), nullptr, Eigen::Vector2d(9, 9));
  ASSERT_TRUE(planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()}).plan_usable);
  // The robot was pushed into the obstacle: the held state itself collides, so no remaining
  // plan from it can pass the dense check.
  RobotState pushed = stateAt(planner.trajectory(), 1);
  pushed.q = Eigen::Vector2d(5.0, 5.0);
  const PlanUpdate update = planner.update(pushed);
  EXPECT_FALSE(update.plan_usable);
  EXPECT_FALSE(update.note.empty());
}

// Bounded step: a budget no solve can meet returns the warm start itself as the best iterate
// (and says so), a repair with it tries no initialisation and says why; a budget that never
// binds gives bit-identical plans to no budget at all.
TEST(IncrementalPlanner, AReplanBudgetBoundsTheReplanAndTheRepair) {
  const RobotModel robot(RobotType::kPoint, {BodySphere{0.2, {0, 0}}});
  IncrementalPlannerSettings tight = referenceSettings();
  tight.replan_budget_s = 1e-9;
  IncrementalGpmp2Planner bounded(centralObstacleWorld(), robot, tight, nullptr,
                                  Eigen::Vector2d(9, 9));
  ASSERT_TRUE(bounded.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()}).plan_usable);
  const Trajectory before = bounded.trajectory();
  RobotState pushed = stateAt(before, 1);
  pushed.q[1] += 0.3;  // far enough off the plan that an unbounded replan moves x_2 …
  const PlanUpdate update = bounded.update(pushed);
  EXPECT_LE(update.solver_iterations, 1);  // Ceres reads the clock after an iteration
  EXPECT_NE(update.note.find("replan budget"), std::string::npos) << update.note;
  for (int i = 2; i <= before.numIntervals(); ++i) {  // … the best iterate is the warm start
    ASSERT_EQ(std::memcmp(bounded.trajectory().state(i), before.state(i), 4 * sizeof(double)), 0);
  }
  const PlanUpdate repaired = bounded.repair(pushed, [](const auto&) { return true; });
  EXPECT_FALSE(repaired.plan_usable);
  EXPECT_NE(repaired.note.find("replan budget"), std::string::npos) << repaired.note;
  EXPECT_EQ(repaired.solver_iterations, 0);

  IncrementalPlannerSettings generous = referenceSettings();
  generous.replan_budget_s = 1e3;
  IncrementalGpmp2Planner a(centralObstacleWorld(), robot, generous, nullptr, Eigen::Vector2d(9, 9));
  IncrementalGpmp2Planner b(centralObstacleWorld(), robot, referenceSettings(), nullptr,
                            Eigen::Vector2d(9, 9));
  a.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()});
  b.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()});
  const PlanUpdate ua = a.update(pushed);
  const PlanUpdate ub = b.update(pushed);
  EXPECT_GT(ub.solver_iterations, 0);
  EXPECT_EQ(ua.solver_iterations, ub.solver_iterations);
  EXPECT_EQ(a.trajectory().data(), b.trajectory().data());

  IncrementalPlannerSettings bad = referenceSettings();
  bad.replan_budget_s = 0.0;
  EXPECT_THROW(IncrementalGpmp2Planner(centralObstacleWorld(), robot, bad, nullptr,
                                       Eigen::Vector2d(9, 9)),
               std::invalid_argument);
}

TEST(IncrementalPlanner, GpSamplesAddedBetweenReplansReachTheRiskFactor) {
  // Obstacle-free world; the GP starts with no hazard anywhere near the straight line.
  const auto world = std::make_shared<const World>(
      makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{100.0, 0.8, 0.5});
  RiskCostParameters risk_parameters;
  risk_parameters.beta = 0.05;
  risk_parameters.alpha = 30.0;
  risk_parameters.gamma = 0.1;
  auto risk = std::make_shared<const RiskCost>(gp, risk_parameters);
  gp->addSample(Eigen::Vector2d(1, 1), 0.0);

  IncrementalGpmp2Planner planner(world, RobotModel(RobotType::kPoint, {BodySphere{0.2, {0, 0}}}),
                                  referenceSettings(), risk, Eigen::Vector2d(9, 9));
  ASSERT_TRUE(planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()}).plan_usable);
  const Trajectory before = planner.trajectory();

  // The owner learns of a hot spot on the planned line (the GP handle is shared).
  for (double dx = -0.6; dx <= 0.6 + 1e-9; dx += 0.3) {
    for (double dy = -0.6; dy <= 0.6 + 1e-9; dy += 0.3) gp->addSample(Eigen::Vector2d(5 + dx, 5 + dy), 80.0);
  }
  auto maxRisk = [&](const Trajectory& t) {
    double worst = 0.0;
    const Trajectory dense = densify(t, 10);
    for (int i = 0; i <= dense.numIntervals(); ++i) worst = std::max(worst, risk->risk(dense.q(i)));
    return worst;
  };
  // The risk term is a soft penalty: the optimum sits at the α level set, within a hair.
  constexpr double kSoftConstraintSlack = 0.02;  // relative to α
  ASSERT_GT(maxRisk(before), 2.0 * risk_parameters.alpha);
  ASSERT_TRUE(planner.update(stateAt(before, 1)).plan_usable);
  EXPECT_LT(maxRisk(planner.trajectory()), (1.0 + kSoftConstraintSlack) * risk_parameters.alpha);
}

TEST(IncrementalPlanner, RejectsAGoalOfTheWrongDimension) {
  EXPECT_THROW(IncrementalGpmp2Planner(centralObstacleWorld(),
                                       RobotModel(RobotType::kCar, {BodySphere{0.2, {0, 0}}}),
                                       referenceSettings(), nullptr, Eigen::Vector2d(9, 9)),
               std::invalid_argument);
}

// Flexible arrival both ways: a plan slower than slow_ratio × the nominal speed (with time to
// spare) is re-timed over fewer intervals, so a horizon lengthened for a detour the optimiser
// then dropped does not leave the robot crawling.
TEST(IncrementalPlanner, ASlowPlanIsRetimedAtTheNominalSpeed) {
  const RobotModel point(RobotType::kPoint, {BodySphere{0.2, {0, 0}}});
  const RobotState start{0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()};
  const Eigen::Vector2d goal(3, 1);  // 2 m in 10 s: 0.2 m/s
  IncrementalPlannerSettings settings = referenceSettings();
  settings.nominal_speed_mps = 0.8;
  IncrementalGpmp2Planner retiming(centralObstacleWorld(), point, settings, nullptr, goal);
  ASSERT_TRUE(retiming.start(start).plan_usable);
  const double nominal_time = 2.0 / 0.8;
  EXPECT_GE(retiming.trajectory().totalTime(), nominal_time);
  EXPECT_LE(retiming.trajectory().totalTime(), nominal_time + 2.0 * retiming.trajectory().dt());

  settings.slow_ratio = 0.0;  // only lateness re-times
  IncrementalGpmp2Planner keeping(centralObstacleWorld(), point, settings, nullptr, goal);
  ASSERT_TRUE(keeping.start(start).plan_usable);
  EXPECT_NEAR(keeping.trajectory().totalTime(), 10.0, 1e-9);
}

// A car whose heading has wound up by −2π (it turned a full circle on the way) plans to a goal
// heading 0 on its own branch: no spin of 2π anywhere on the plan, not even in the last
// interval, and the plan passes under the turn-rate check's view (|Δθ| per interval small).
TEST(IncrementalPlanner, AWoundHeadingIsNotUnwoundByASpin) {
  const double two_pi = 6.283185307179586;
  const RobotModel car(RobotType::kCar, {BodySphere{0.2, {0, 0}}});
  IncrementalPlannerSettings settings = referenceSettings();
  settings.nominal_speed_mps = 0.5;
  IncrementalGpmp2Planner planner(centralObstacleWorld(), car, settings, nullptr,
                                  Eigen::Vector3d(4, 1, 0));
  const RobotState start{0.0, Eigen::Vector3d(1, 1, 0.1 - two_pi), Eigen::Vector3d::Zero()};
  ASSERT_TRUE(planner.start(start).plan_usable);
  const Trajectory dense = densify(planner.trajectory(), 4);
  double max_step = 0.0;
  for (int i = 0; i <= dense.numIntervals(); ++i) {
    EXPECT_LT(std::abs(dense.q(i)[2] - (0.1 - two_pi)), 1.0) << i;
    if (i > 0) max_step = std::max(max_step, std::abs(dense.q(i)[2] - dense.q(i - 1)[2]));
  }
  EXPECT_LT(max_step, 0.1);
}

// The car's nonholonomic residual at the interpolation points too: a car moving at 0.6 m/s
// with its heading 0.3–1.4 rad off the line to its goal plans a turn whose dense reference
// (what the plan check tests and the tracker follows) moves along the heading; at the support
// states alone the interpolation between them slips by up to 0.08 rad here.
TEST(IncrementalPlanner, ACarPlanMovesAlongItsHeadingBetweenSupportStatesToo) {
  const RobotModel car(RobotType::kCar, {BodySphere{0.2, {0, 0}}});
  for (bool interpolated : {true, false}) {
    double worst = 0.0;
    for (double heading : {0.3, 0.6, 1.0, 1.4}) {
      IncrementalPlannerSettings settings = referenceSettings();
      settings.optimizer.kinematics_at_interpolated_points = interpolated;
      settings.optimizer.num_intervals = 20;
      settings.optimizer.total_time_s = 6.0;
      IncrementalGpmp2Planner planner(centralObstacleWorld(), car, settings, nullptr,
                                      Eigen::Vector3d(3, 1, 0));
      const RobotState start{0.0, Eigen::Vector3d(1, 1, heading),
                             Eigen::Vector3d(0.6 * std::cos(heading), 0.6 * std::sin(heading), 0)};
      ASSERT_TRUE(planner.start(start).plan_usable);
      // The independent dense check's slip: over dense states moving at ≥ kSlipMinSpeedMps.
      worst = std::max(worst, evaluatePlan(*centralObstacleWorld(), car, planner.trajectory())
                                  .max_slip_angle_rad);
    }
    if (interpolated) {
      EXPECT_LT(worst, 0.01);
    } else {
      EXPECT_GT(worst, 0.03);  // the contrast: the case still shows what the residuals fix
    }
  }
}

}  // namespace
}  // namespace riskplan
