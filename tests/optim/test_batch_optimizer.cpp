// Batch trajectory optimisation: plans judged by the independent dense check, the
// nonholonomic constraint, the risk factor's effect, and the held-state contract.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "factor_test_utils.h"
#include "riskplan/core/collision_checker.h"
#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"

namespace riskplan {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kPi = 3.14159265358979323846;
// Slip-angle bound for the car plan at support and dense points with |v| ≥ kSlipMinSpeedMps.
constexpr double kMaxSlipAngleRad = 0.05;
constexpr int kDenseCheckPointsPerInterval = 20;

RobotModel pointRobot() { return RobotModel(RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}}); }

// A 0.8 m × 0.4 m car: three discs along its axis.
RobotModel carRobot() {
  return RobotModel(RobotType::kCar, {BodySphere{0.2, {-0.2, 0.0}}, BodySphere{0.2, {0.0, 0.0}},
                                      BodySphere{0.2, {0.2, 0.0}}});
}

std::shared_ptr<const World> referenceWorld() {
  return std::make_shared<const World>(makeWorld(testing::referenceOccupancy()));
}

std::shared_ptr<const World> corridorWorld() {
  return std::make_shared<const World>(
      makeWorld(loadMapServerMap(std::string(RISKPLAN_SOURCE_DIR) + "/data/maps/corridor.yaml")));
}

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

// Independent collision verdict: GP-densified configurations straight into checkCollisions.
CollisionReport denseCollisionCheck(const World& world, const RobotModel& robot,
                                    const Trajectory& trajectory) {
  return checkCollisions(world, robot,
                         configurations(densify(trajectory, kDenseCheckPointsPerInterval)));
}

void expectEndpointsHeld(const Trajectory& initial, const Trajectory& result) {
  const int n = initial.numIntervals();
  for (int j = 0; j < initial.stateDim(); ++j) {
    EXPECT_EQ(result.state(0)[j], initial.state(0)[j]);
    EXPECT_EQ(result.state(n)[j], initial.state(n)[j]);
  }
}

// Max slip angle over support states and dense points moving at ≥ kSlipMinSpeedMps.
double maxSlipAngle(const Trajectory& trajectory) {
  double worst = 0.0;
  const Trajectory dense = densify(trajectory, kDenseCheckPointsPerInterval);  // keeps supports
  for (int i = 0; i < dense.numStates(); ++i) {
    const double* x = dense.state(i);
    if (std::hypot(x[3], x[4]) < kSlipMinSpeedMps) continue;
    const double lateral = x[4] * std::cos(x[2]) - x[3] * std::sin(x[2]);
    const double along = x[3] * std::cos(x[2]) + x[4] * std::sin(x[2]);
    worst = std::max(worst, std::atan2(std::abs(lateral), std::abs(along)));
  }
  return worst;
}

TEST(Trajectory, StraightLineInitialisation) {
  const Trajectory t = straightLineTrajectory(vec({1, 1, 0.3}), vec({9, 9, 2.0}), 49, 10.0);
  ASSERT_EQ(t.numStates(), 50);
  EXPECT_NEAR(t.dt(), 10.0 / 49, kTolerance);
  EXPECT_EQ(t.qdot(0).norm(), 0.0);
  EXPECT_EQ(t.qdot(49).norm(), 0.0);
  EXPECT_EQ(t.q(0)[2], 0.3);
  EXPECT_EQ(t.q(49)[2], 2.0);
  for (int i = 1; i < 49; ++i) {
    EXPECT_NEAR(t.q(i)[0], 1.0 + 8.0 * i / 49, 1e-12);
    EXPECT_NEAR(t.q(i)[1], t.q(i)[0], 1e-12);
    EXPECT_NEAR(t.q(i)[2], kPi / 4, 1e-12);
    EXPECT_NEAR(t.qdot(i)[0], 0.8, 1e-12);
    EXPECT_EQ(t.qdot(i)[2], 0.0);
  }
  // The tie-break bend is perpendicular, zero at the ends, a·sin(πs) in the middle.
  const Trajectory bent = straightLineTrajectory(vec({0, 0}), vec({10, 0}), 10, 10.0, 0.1);
  EXPECT_NEAR(bent.q(5)[1], 0.1, 1e-12);
  EXPECT_NEAR(bent.q(5)[0], 5.0, 1e-12);
  EXPECT_NEAR(bent.qdot(5)[1], 0.0, 1e-12);
  EXPECT_THROW(straightLineTrajectory(vec({0, 0}), vec({1, 1, 0}), 10, 1.0), std::invalid_argument);
  EXPECT_THROW(Trajectory(2, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(Trajectory(4, 3, 1.0), std::invalid_argument);
}

TEST(Trajectory, PolylineInitialisationIsEvenInArcLength) {
  const Trajectory t =
      polylineTrajectory({vec({0, 0, 0}), vec({4, 0, 9.9}), vec({4, 4, 0})}, 8, 8.0);
  EXPECT_NEAR(t.q(2)[0], 2.0, 1e-12);
  EXPECT_NEAR(t.q(6)[1], 2.0, 1e-12);
  EXPECT_NEAR(t.q(6)[2], kPi / 2, 1e-12);
  EXPECT_NEAR(t.qdot(6)[1], 1.0, 1e-12);
  EXPECT_EQ(t.qdot(8).norm(), 0.0);
}

TEST(Trajectory, DensifyInterpolatesAndKeepsSupportStates) {
  Trajectory t = straightLineTrajectory(vec({1, 1}), vec({9, 9}), 10, 5.0, 0.3);
  const Trajectory dense = densify(t, 4);
  ASSERT_EQ(dense.numIntervals(), 50);
  EXPECT_NEAR(dense.dt(), t.dt() / 5, kTolerance);
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_EQ(dense.state(5 * i)[j], t.state(i)[j]);
  }
  for (int k = 0; k < dense.numStates(); ++k) {
    const Eigen::VectorXd x = t.interpolate(dense.time(k));
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(dense.state(k)[j], x[j], 1e-9);
  }
}

TEST(TrajectoryOptimizer, RejectsBadSettings) {
  const auto world = referenceWorld();
  OptimizerSettings settings;
  settings.obstacle_sigma = 0.0;
  EXPECT_THROW(TrajectoryOptimizer(world, pointRobot(), settings), std::invalid_argument);
  settings = {};
  settings.qc = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THROW(TrajectoryOptimizer(world, pointRobot(), settings), std::invalid_argument);
  settings = {};
  settings.interpolation_points = -1;
  EXPECT_THROW(TrajectoryOptimizer(world, pointRobot(), settings), std::invalid_argument);
  EXPECT_THROW(TrajectoryOptimizer(nullptr, pointRobot()), std::invalid_argument);
  const TrajectoryOptimizer optimizer(world, pointRobot());
  const Trajectory car_trajectory = straightLineTrajectory(vec({1, 1, 0}), vec({9, 9, 0}), 9, 5);
  EXPECT_THROW(optimizer.optimize(car_trajectory), std::invalid_argument);
  const Trajectory t = optimizer.initialTrajectory(vec({1, 1}), vec({9, 9}));
  EXPECT_THROW(optimizer.optimize(t, 0), std::invalid_argument);
  EXPECT_THROW(optimizer.optimize(t, t.numIntervals() + 1), std::invalid_argument);
}

// The reference problem (docs/math.md#reference-problem, GPMP2's example): 50 support states
// over 10 s.
TEST(TrajectoryOptimizer, PointRobotAroundCentralObstacle) {
  const auto world = referenceWorld();
  const TrajectoryOptimizer optimizer(world, pointRobot());
  const Trajectory initial = optimizer.initialTrajectory(vec({1, 1}), vec({9, 9}));
  ASSERT_FALSE(denseCollisionCheck(*world, pointRobot(), initial).collision_free);

  const OptimizationResult result = optimizer.optimize(initial);
  ASSERT_TRUE(result.solver.solution_usable) << result.solver.solver_report;
  const CollisionReport check = denseCollisionCheck(*world, pointRobot(), result.trajectory);
  EXPECT_TRUE(check.collision_free) << "clearance " << check.min_clearance;
  EXPECT_TRUE(result.check.collision_free);
  EXPECT_NEAR(result.check.min_clearance_m, check.min_clearance, 0.01);
  expectEndpointsHeld(initial, result.trajectory);
  // Around a circle of radius 1.5: longer than the 11.31 m diagonal, not absurdly so.
  EXPECT_GT(result.check.path_length_m, 11.4);
  EXPECT_LT(result.check.path_length_m, 13.5);
  EXPECT_GT(result.check.num_dense_points, 2 * result.check.path_length_m / 0.05);
  EXPECT_GT(result.costs.prior, 0.0);
  EXPECT_NEAR(result.costs.total, result.solver.final_cost, 1e-9 * result.solver.final_cost);
  EXPECT_LT(result.solver.final_cost, result.solver.initial_cost);
  EXPECT_EQ(result.costs.risk, 0.0);
  EXPECT_EQ(result.costs.nonholonomic, 0.0);
}

TEST(TrajectoryOptimizer, CarAroundCentralObstacleRespectsNonholonomy) {
  const auto world = referenceWorld();
  const TrajectoryOptimizer optimizer(world, carRobot());
  const Trajectory initial =
      optimizer.initialTrajectory(vec({1, 1, kPi / 4}), vec({9, 9, kPi / 4}));
  const OptimizationResult result = optimizer.optimize(initial);
  ASSERT_TRUE(result.solver.solution_usable) << result.solver.solver_report;
  const CollisionReport check = denseCollisionCheck(*world, carRobot(), result.trajectory);
  EXPECT_TRUE(check.collision_free) << "clearance " << check.min_clearance;
  expectEndpointsHeld(initial, result.trajectory);
  EXPECT_LE(maxSlipAngle(result.trajectory), kMaxSlipAngleRad);
  EXPECT_LE(result.check.max_slip_angle_rad, kMaxSlipAngleRad);
  // The heading really turns (the car steers around the obstacle, it does not crab).
  double max_heading_change = 0.0;
  for (int i = 0; i < result.trajectory.numStates(); ++i) {
    max_heading_change =
        std::max(max_heading_change, std::abs(result.trajectory.q(i)[2] - kPi / 4));
  }
  EXPECT_GT(max_heading_change, 0.2);
}

// The corridor map: a wall across y ∈ [4.5, 5.5] with gaps at x ∈ [2, 3.5] and [6.5, 8].
// (a) straight line from (1, 1) to (6, 9) clips the left gap's right edge;
// (b) (1, 1) → (9, 9) seeded through a via point whose disc overlaps the left gap's edge.
TEST(TrajectoryOptimizer, PointAndCarThroughCorridor) {
  const auto world = corridorWorld();
  for (const RobotModel& robot : {pointRobot(), carRobot()}) {
    const bool car = robot.type() == RobotType::kCar;
    const TrajectoryOptimizer optimizer(world, robot);
    const double heading_a = std::atan2(8.0, 5.0);
    std::vector<Trajectory> initials;
    initials.push_back(
        car ? optimizer.initialTrajectory(vec({1, 1, heading_a}), vec({6, 9, heading_a}))
            : optimizer.initialTrajectory(vec({1, 1}), vec({6, 9})));
    initials.push_back(
        car ? polylineTrajectory({vec({1, 1, kPi / 2}), vec({3.4, 5, 0}), vec({9, 9, 0.0})}, 49,
                                 10.0)
            : polylineTrajectory({vec({1, 1}), vec({3.4, 5}), vec({9, 9})}, 49, 10.0));
    for (std::size_t k = 0; k < initials.size(); ++k) {
      SCOPED_TRACE(std::string(car ? "car" : "point") + " case " + std::to_string(k));
      const Trajectory& initial = initials[k];
      ASSERT_FALSE(denseCollisionCheck(*world, robot, initial).collision_free);
      const OptimizationResult result = optimizer.optimize(initial);
      ASSERT_TRUE(result.solver.solution_usable) << result.solver.solver_report;
      const CollisionReport check = denseCollisionCheck(*world, robot, result.trajectory);
      EXPECT_TRUE(check.collision_free) << "clearance " << check.min_clearance;
      EXPECT_TRUE(result.check.collision_free);
      expectEndpointsHeld(initial, result.trajectory);
      if (car) {
        EXPECT_LE(maxSlipAngle(result.trajectory), kMaxSlipAngleRad);
      }
    }
  }
}

// States [0, first_free) are bit-identical after the solve, and the ones before the held
// state are not in the problem at all: NaN there cannot reach the solver.
TEST(TrajectoryOptimizer, HeldStatesAreUntouchedAndEarlierStatesUnused) {
  const auto world = referenceWorld();
  const TrajectoryOptimizer optimizer(world, pointRobot());
  const OptimizationResult first =
      optimizer.optimize(optimizer.initialTrajectory(vec({1, 1}), vec({9, 9})));
  ASSERT_TRUE(first.solver.solution_usable);

  Trajectory warm = first.trajectory;
  constexpr int kFirstFree = 12;
  // Push the future part off its optimum so the re-solve has work to do.
  for (int i = kFirstFree; i < warm.numIntervals(); ++i) warm.q(i)[0] += 0.05;
  Trajectory poisoned = warm;
  for (int i = 0; i < kFirstFree - 1; ++i) {
    for (int j = 0; j < 4; ++j) poisoned.state(i)[j] = std::numeric_limits<double>::quiet_NaN();
  }
  const OptimizationResult again = optimizer.optimize(poisoned, kFirstFree);
  ASSERT_TRUE(again.solver.solution_usable) << again.solver.solver_report;
  EXPECT_GT(again.solver.iterations, 0);
  for (int i = 0; i < kFirstFree; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double before = poisoned.state(i)[j];
      const double after = again.trajectory.state(i)[j];
      EXPECT_TRUE(std::isnan(before) ? std::isnan(after) : before == after) << i << "," << j;
    }
  }
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(again.trajectory.state(warm.numIntervals())[j], warm.state(warm.numIntervals())[j]);
  }
  // The same window solved without the poison gives the same free states.
  const OptimizationResult clean = optimizer.optimize(warm, kFirstFree);
  for (int i = kFirstFree; i < warm.numIntervals(); ++i) {
    for (int j = 0; j < 4; ++j)
      EXPECT_EQ(clean.trajectory.state(i)[j], again.trajectory.state(i)[j]);
  }
  // Nothing free: the input comes back unchanged.
  const OptimizationResult none = optimizer.optimize(warm, warm.numIntervals());
  EXPECT_TRUE(none.solver.solution_usable);
  EXPECT_EQ(none.solver.iterations, 0);
  EXPECT_EQ(none.trajectory.data(), warm.data());
}

// Risk: obstacle-free world, one hazard source on the straight line from start to goal, a GP
// trained on a grid of noisy samples with fixed hyperparameters that fit it.
class RiskPlanTest : public ::testing::Test {
 protected:
  static constexpr double kAlpha = 30.0;
  // The risk factor is a penalty sampled at the support and interpolated points: between
  // them, and where the penalty balances the prior, the plan may graze the boundary by a few
  // hundredths of a hazard unit (measured: +0.013 at 20 dense points per interval).
  static constexpr double kCvarTolerance = 0.1;

  RiskPlanTest() {
    OccupancyGrid free_grid(Eigen::Vector2d::Zero(), 0.05, 200, 200);
    world_ = std::make_shared<const World>(makeWorld(free_grid));
    HazardSource source;
    source.centre = Eigen::Vector2d(5.0, 5.0);
    source.orbit_radius = 0.0;
    field_ = HazardField({source});
    HazardSensor sensor(field_, 0.5, 424242);
    gp_ = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 0.8, 0.5});
    constexpr int kGrid = 15;  // 15 × 15 over [0, 10]², 0.71 m apart
    for (int i = 0; i < kGrid; ++i) {
      for (int j = 0; j < kGrid; ++j) {
        const Eigen::Vector2d p(10.0 * i / (kGrid - 1), 10.0 * j / (kGrid - 1));
        gp_->addSample(p, sensor.measure(p));
      }
    }
    RiskCostParameters parameters;
    parameters.metric = RiskMetricKind::kConditionalValueAtRisk;
    parameters.beta = 0.05;
    parameters.alpha = kAlpha;
    parameters.gamma = 0.1;
    risk_ = std::make_shared<RiskCost>(gp_, parameters);
  }

  // Independent of RiskCost: CVaR_β = μ + σ φ(z_β)/β straight from the GP posterior.
  double maxCvarAlong(const Trajectory& trajectory) const {
    const RiskMetric cvar(RiskMetricKind::kConditionalValueAtRisk, 0.05);
    const Trajectory dense = densify(trajectory, kDenseCheckPointsPerInterval);
    double worst = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < dense.numStates(); ++i) {
      const GpPrediction p = gp_->predict(dense.q(i).head<2>(), false);
      worst = std::max(worst, p.mean + cvar.coefficient() * p.stddev);
    }
    return worst;
  }

  double maxTrueHazardAlong(const Trajectory& trajectory) const {
    const Trajectory dense = densify(trajectory, kDenseCheckPointsPerInterval);
    double worst = 0.0;
    for (int i = 0; i < dense.numStates(); ++i) {
      worst = std::max(worst, field_.value(dense.q(i).head<2>()));
    }
    return worst;
  }

  std::shared_ptr<const World> world_;
  HazardField field_;
  std::shared_ptr<GaussianProcess> gp_;
  std::shared_ptr<const RiskCost> risk_;
};

TEST_F(RiskPlanTest, RiskFactorMovesThePathOutOfTheHighCvarRegion) {
  // The GP fits: its mean at the peak is near the true 100 and low far away.
  EXPECT_NEAR(gp_->predict(Eigen::Vector2d(5.0, 5.0), false).mean, 100.0, 5.0);
  EXPECT_LT(maxCvarAlong(straightLineTrajectory(vec({1, 1}), vec({1, 9}), 10, 1.0)), kAlpha);

  OptimizerSettings risk_free_settings;
  risk_free_settings.use_risk = false;
  const TrajectoryOptimizer risk_free(world_, pointRobot(), risk_free_settings, risk_);
  const TrajectoryOptimizer risk_aware(world_, pointRobot(), OptimizerSettings{}, risk_);
  const Trajectory initial = risk_aware.initialTrajectory(vec({1, 1}), vec({9, 9}));

  const OptimizationResult blind = risk_free.optimize(initial);
  const OptimizationResult aware = risk_aware.optimize(initial);
  ASSERT_TRUE(blind.solver.solution_usable);
  ASSERT_TRUE(aware.solver.solution_usable) << aware.solver.solver_report;

  const double blind_cvar = maxCvarAlong(blind.trajectory);
  const double aware_cvar = maxCvarAlong(aware.trajectory);
  EXPECT_GT(blind_cvar, 2.0 * kAlpha);  // the risk-free plan crosses the peak
  EXPECT_LE(aware_cvar, kAlpha + kCvarTolerance) << "risk-aware plan's max CVaR";
  EXPECT_NEAR(aware.check.max_risk, aware_cvar, 0.5);  // the report agrees
  EXPECT_TRUE(aware.check.collision_free);
  EXPECT_LT(maxTrueHazardAlong(aware.trajectory), kAlpha);
  EXPECT_GT(maxTrueHazardAlong(blind.trajectory), 90.0);
  EXPECT_EQ(blind.costs.risk, 0.0);
  EXPECT_GT(aware.costs.prior, blind.costs.prior);  // the detour costs smoothness
  expectEndpointsHeld(initial, aware.trajectory);
}

// The dense check visits points by decreasing bound and stops early; it must report exactly
// what evaluating r_β at every dense point reports: the same maximum and the first point
// attaining it, bit for bit, for plans across the peak, along its flank and far from it.
TEST_F(RiskPlanTest, DenseCheckMaxRiskIsTheMaximumOverEveryDensePoint) {
  const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> plans = {
      {vec({1, 1}), vec({9, 9})}, {vec({1, 3.5}), vec({9, 4.5})}, {vec({0.5, 9}), vec({9.5, 9.5})}};
  for (const auto& [from, to] : plans) {
    const Trajectory plan = straightLineTrajectory(from, to, 20, 8.0);
    const DenseCheck report = evaluatePlan(*world_, pointRobot(), plan, risk_.get());
    ASSERT_TRUE(report.risk_evaluated);
    // dense = N (k + 1) + 1 states for k interior points per interval.
    const int per_interval = (report.num_dense_points - 1) / plan.numIntervals() - 1;
    const Trajectory dense = densify(plan, per_interval);
    ASSERT_EQ(dense.numStates(), report.num_dense_points);
    double worst = -std::numeric_limits<double>::infinity();
    Eigen::Vector2d worst_point = Eigen::Vector2d::Zero();
    for (int i = 0; i < dense.numStates(); ++i) {
      const double r = risk_->risk(dense.q(i).head<2>());
      if (r > worst) {
        worst = r;
        worst_point = dense.q(i).head<2>();
      }
    }
    EXPECT_EQ(report.max_risk, worst) << from.transpose();
    EXPECT_EQ(report.max_risk_point.x(), worst_point.x());
    EXPECT_EQ(report.max_risk_point.y(), worst_point.y());
  }
}

// The batched risk evaluation (one GP solve for every risk factor of a Ceres evaluation) and
// one solve per factor optimise to the same plan: the values agree to rounding, so the LM
// steps and the result agree to far below a millimetre.
TEST_F(RiskPlanTest, BatchedRiskEvaluationGivesTheSamePlan) {
  OptimizerSettings batched_settings;
  OptimizerSettings alone_settings;
  alone_settings.batch_risk_evaluations = false;
  for (const bool car : {false, true}) {
    const RobotModel robot = car ? carRobot() : pointRobot();
    const TrajectoryOptimizer batched(world_, robot, batched_settings, risk_);
    const TrajectoryOptimizer alone(world_, robot, alone_settings, risk_);
    const Eigen::VectorXd start = car ? vec({1, 1, 0.785}) : vec({1, 1});
    const Eigen::VectorXd goal = car ? vec({9, 9, 0.785}) : vec({9, 9});
    const Trajectory initial = batched.initialTrajectory(start, goal);
    const OptimizationResult a = batched.optimize(initial);
    const OptimizationResult b = alone.optimize(initial);
    ASSERT_TRUE(a.solver.solution_usable);
    ASSERT_TRUE(b.solver.solution_usable);
    EXPECT_GT(maxCvarAlong(initial), 2.0 * kAlpha);  // the risk factors did real work
    EXPECT_EQ(a.solver.iterations, b.solver.iterations) << (car ? "car" : "point");
    for (int i = 0; i < initial.numStates(); ++i) {
      EXPECT_LT((a.trajectory.q(i) - b.trajectory.q(i)).norm(), 1e-6) << i;
    }
    EXPECT_NEAR(a.costs.risk, b.costs.risk, 1e-9 * (1.0 + b.costs.risk));
  }
}

}  // namespace
}  // namespace riskplan

namespace riskplan {
namespace {

// A diverged solve can put states kilometres away or make them NaN; the dense check must
// reject such a plan at once instead of densifying it into billions of points.
TEST(DenseCheck, PlanLeavingTheWorldFailsTheCheckWithoutDensifying) {
  const auto world = referenceWorld();
  Trajectory wild = straightLineTrajectory(vec({1, 1}), vec({9, 9}), 49, 10.0);
  wild.setState(20, vec({1e7, -1e7, 0, 0}));
  const DenseCheck report = evaluatePlan(*world, pointRobot(), wild);
  EXPECT_TRUE(report.evaluated);
  EXPECT_FALSE(report.collision_free);
  EXPECT_FALSE(report.inside_bounds);
  EXPECT_LT(report.num_dense_points, 10000);

  wild.setState(20, vec({std::nan(""), 5, 0, 0}));
  EXPECT_FALSE(evaluatePlan(*world, pointRobot(), wild).collision_free);
}

}  // namespace
}  // namespace riskplan
