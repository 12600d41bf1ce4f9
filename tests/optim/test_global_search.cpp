// Global search: candidates judged by independent checks (winding angle about the obstacle,
// fine numerical ∫ f ds, the dense collision check on the initial trajectory, gap crossings on
// the corridor map), not by the search's own signatures and costs.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "factor_test_utils.h"
#include "winding.h"
#include "riskplan/core/collision_checker.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/optim/global_search.h"
#include "riskplan/optim/trajectory.h"

namespace riskplan {
namespace {

using testing::sweptAngle;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFineStepM = 0.002;     // independent ∫ f ds step
constexpr double kCostAgreement = 0.03;  // reported J vs fine ∫ f ds, relative
constexpr int kDenseCheckPointsPerInterval = 20;
constexpr double kMaxHeadingStepRad = 0.35;  // between consecutive interior support states
constexpr double kSpeedTolerance = 1e-9;

// Default settings with a budget no test run reaches (sanitiser builds, a loaded machine), so
// outcomes never depend on timing; speed is the benchmark's business.
GlobalSearchSettings untimedSettings() {
  GlobalSearchSettings settings;
  settings.time_budget_s = 60.0;
  return settings;
}

World centralObstacleWorld() { return makeWorld(testing::referenceOccupancy()); }

World freeWorld() { return makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)); }

World corridorWorld() {
  return makeWorld(loadMapServerMap(std::string(RISKPLAN_SOURCE_DIR) + "/data/maps/corridor.yaml"));
}

RobotModel pointRobot() { return RobotModel(RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}}); }

RobotModel carRobot() {
  return RobotModel(RobotType::kCar, {BodySphere{0.2, {-0.2, 0.0}}, BodySphere{0.2, {0.0, 0.0}},
                                      BodySphere{0.2, {0.2, 0.0}}});
}

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

// Hazard bump on the start–goal line of the free world.
double hazardCost(const Eigen::Vector2d& p) {
  return 1.0 + 20.0 * std::exp(-(p - Eigen::Vector2d(5.0, 5.0)).squaredNorm() / (2.0 * 0.8 * 0.8));
}

// ∫ f ds along the polyline by the midpoint rule at steps ≤ kFineStepM.
template <typename F>
double fineLineIntegral(const std::vector<Eigen::Vector2d>& polyline, F f) {
  double total = 0.0;
  for (std::size_t m = 1; m < polyline.size(); ++m) {
    const Eigen::Vector2d a = polyline[m - 1];
    const Eigen::Vector2d b = polyline[m];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kFineStepM)));
    const double ds = (b - a).norm() / steps;
    for (int s = 0; s < steps; ++s) total += f(a + (b - a) * ((s + 0.5) / steps)) * ds;
  }
  return total;
}

// x where the polyline first crosses the horizontal line y = y0 (NaN if it never does).
double crossingX(const std::vector<Eigen::Vector2d>& polyline, double y0) {
  for (std::size_t m = 1; m < polyline.size(); ++m) {
    const Eigen::Vector2d a = polyline[m - 1];
    const Eigen::Vector2d b = polyline[m];
    if ((a.y() - y0) * (b.y() - y0) <= 0.0 && a.y() != b.y()) {
      return a.x() + (y0 - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    }
  }
  return std::nan("");
}

void expectCollisionFree(const World& world, const RobotModel& robot, const GlobalPath& path,
                         const Eigen::VectorXd& start_q, const Eigen::VectorXd& goal_q) {
  const Trajectory initial = initialTrajectoryFromPath(path, start_q, goal_q, 60, 1.0);
  const CollisionReport report =
      checkCollisions(world, robot, configurations(densify(initial, kDenseCheckPointsPerInterval)));
  EXPECT_TRUE(report.collision_free) << "first collision at index " << report.first_collision_index
                                     << " (" << report.first_collision_point.transpose() << ")";
  EXPECT_TRUE(report.inside_bounds);
  for (const Eigen::Vector2d& p : path.waypoints) EXPECT_TRUE(world.bounds.contains(p));
}

TEST(GlobalSearch, CentralObstacleGivesOneCandidateEachSide) {
  const World world = centralObstacleWorld();
  const Eigen::Vector2d start(1.0, 5.0);
  const Eigen::Vector2d goal(9.0, 5.0);
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = 0.35;
  const GlobalSearchResult result = globalSearch(world, nullptr, start, goal, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_EQ(result.holes.size(), 1u);
  ASSERT_GE(result.paths.size(), 2u);
  EXPECT_LE(result.paths.size(), 4u);
  const GlobalPath& first = result.paths[0];
  const GlobalPath& second = result.paths[1];
  EXPECT_NE(first.signature, second.signature);
  EXPECT_LE(first.cost, second.cost);

  const Eigen::Vector2d centre(5.0, 5.0);
  const double swept_first = sweptAngle(first.waypoints, centre);
  const double swept_second = sweptAngle(second.waypoints, centre);
  EXPECT_NEAR(std::abs(swept_first), kPi, 1e-6);  // start and goal are opposite the centre
  EXPECT_NEAR(std::abs(swept_second), kPi, 1e-6);
  EXPECT_LT(swept_first * swept_second, 0.0);

  // Shortest path past a disc of radius R + c: two tangents and an arc.
  const double R = 1.5 + settings.clearance_m;
  const double half = 4.0;
  const double tangent = std::sqrt(half * half - R * R);
  const double arc = R * (kPi - 2.0 * std::acos(R / half));
  const double shortest = 2.0 * tangent + arc;
  for (const GlobalPath& path : {first, second}) {
    EXPECT_EQ(homotopySignature(path.waypoints, result.holes), path.signature);
    EXPECT_EQ(path.waypoints.front(), start);
    EXPECT_EQ(path.waypoints.back(), goal);
    EXPECT_GE(path.length_m, shortest - 0.02);
    EXPECT_LT(path.length_m, shortest * 1.03);
    EXPECT_NEAR(path.cost, path.length_m, 1e-9);  // f ≡ 1
    expectCollisionFree(world, pointRobot(), path, vec({1.0, 5.0}), vec({9.0, 5.0}));
  }
}

// Two discs on the start–goal line: four classes (above/below each). Distinct classes are
// checked independently: for paths with the same ends, the swept angles about a disc's centre
// differ by 2π × (winding number of the loop they form), so some disc must show a 2π jump.
TEST(GlobalSearch, TwoObstaclesGiveFourDistinctClasses) {
  ObstacleSet obstacles;
  obstacles.circles.push_back(CircleObstacle{Eigen::Vector2d(3.5, 5.0), 1.0});
  obstacles.circles.push_back(CircleObstacle{Eigen::Vector2d(6.5, 5.0), 1.0});
  const World world = makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200));
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = 0.3;
  const GlobalSearchResult result = globalSearch(world, nullptr, {1.0, 5.0}, {9.0, 5.0}, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_EQ(result.holes.size(), 2u);
  ASSERT_EQ(result.paths.size(), 4u);
  std::vector<std::vector<double>> swept;
  for (const GlobalPath& path : result.paths) {
    swept.push_back({sweptAngle(path.waypoints, obstacles.circles[0].centre),
                     sweptAngle(path.waypoints, obstacles.circles[1].centre)});
    expectCollisionFree(world, pointRobot(), path, vec({1.0, 5.0}), vec({9.0, 5.0}));
  }
  for (std::size_t a = 0; a < swept.size(); ++a) {
    EXPECT_LE(result.paths[a > 0 ? a - 1 : 0].cost, result.paths[a].cost);
    for (std::size_t b = a + 1; b < swept.size(); ++b) {
      const double jump =
          std::max(std::abs(swept[a][0] - swept[b][0]), std::abs(swept[a][1] - swept[b][1]));
      EXPECT_NEAR(jump, 2.0 * kPi, 1e-6) << "paths " << a << " and " << b;
    }
  }
}

// With blocked_cost_threshold = +∞ the cost is evaluated lazily; f = +∞ still blocks.
TEST(GlobalSearch, InfiniteCostBlocks) {
  const World world = freeWorld();
  const auto cost = [](const Eigen::Vector2d& p) {
    return (p - Eigen::Vector2d(5.0, 5.0)).norm() < 1.0 ? std::numeric_limits<double>::infinity()
                                                        : 1.0;
  };
  const GlobalSearchResult result =
      globalSearch(world, cost, {1.0, 5.0}, {9.0, 5.0}, untimedSettings());
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_LT(result.cost_evaluations, static_cast<long>(result.grid_width) * result.grid_height);
  for (const GlobalPath& path : result.paths) {
    EXPECT_TRUE(std::isfinite(path.cost));
    for (double s = 0.0; s <= 1.0; s += 1e-3) {
      for (std::size_t m = 1; m < path.waypoints.size(); ++m) {
        const Eigen::Vector2d p =
            path.waypoints[m - 1] + s * (path.waypoints[m] - path.waypoints[m - 1]);
        EXPECT_GE((p - Eigen::Vector2d(5.0, 5.0)).norm(), 1.0);
      }
    }
  }
}

TEST(GlobalSearch, CarPathsAreCollisionFree) {
  const World world = centralObstacleWorld();
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = carRobot().boundingRadius() + 0.1;
  const GlobalSearchResult result = globalSearch(world, nullptr, {1.0, 1.0}, {9.0, 8.5}, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_GE(result.paths.size(), 2u);
  for (const GlobalPath& path : result.paths) {
    expectCollisionFree(world, carRobot(), path, vec({1.0, 1.0, 0.0}), vec({9.0, 8.5, 0.0}));
  }
}

TEST(GlobalSearch, BestPathAvoidsHazardOnTheStraightLine) {
  const World world = freeWorld();
  const Eigen::Vector2d start(1.0, 5.0);
  const Eigen::Vector2d goal(9.0, 5.0);
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = 0.3;
  const GlobalSearchResult result = globalSearch(world, hazardCost, start, goal, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_FALSE(result.paths.empty());
  EXPECT_TRUE(result.holes.empty());  // no obstacle, no threshold: one class
  const GlobalPath& best = result.paths.front();

  const double straight = fineLineIntegral({start, goal}, hazardCost);
  const double along_best = fineLineIntegral(best.waypoints, hazardCost);
  EXPECT_LT(along_best, 0.8 * straight);
  EXPECT_NEAR(best.cost, along_best, kCostAgreement * along_best);
  double closest = 1e9;
  for (double s = 0.0; s <= 1.0; s += 1e-3) {
    // Distance of the hazard's centre from the path, sampled on every segment.
    for (std::size_t m = 1; m < best.waypoints.size(); ++m) {
      const Eigen::Vector2d p =
          best.waypoints[m - 1] + s * (best.waypoints[m] - best.waypoints[m - 1]);
      closest = std::min(closest, (p - Eigen::Vector2d(5.0, 5.0)).norm());
    }
  }
  EXPECT_GT(closest, 1.0);
  expectCollisionFree(world, pointRobot(), best, vec({1.0, 5.0}), vec({9.0, 5.0}));
}

TEST(GlobalSearch, HazardAboveThresholdIsAHole) {
  const World world = freeWorld();
  GlobalSearchSettings settings = untimedSettings();
  settings.blocked_cost_threshold = 10.0;
  const GlobalSearchResult result =
      globalSearch(world, hazardCost, {1.0, 5.0}, {9.0, 5.0}, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_EQ(result.holes.size(), 1u);
  EXPECT_TRUE(result.holes[0].has_forbidden);
  EXPECT_FALSE(result.holes[0].has_obstacle);
  ASSERT_GE(result.paths.size(), 2u);
  EXPECT_LT(sweptAngle(result.paths[0].waypoints, {5.0, 5.0}) *
                sweptAngle(result.paths[1].waypoints, {5.0, 5.0}),
            0.0);
  for (const GlobalPath& path : result.paths) {
    for (double s = 0.0; s <= 1.0; s += 1e-3) {
      for (std::size_t m = 1; m < path.waypoints.size(); ++m) {
        EXPECT_LT(
            hazardCost(path.waypoints[m - 1] + s * (path.waypoints[m] - path.waypoints[m - 1])),
            10.0);
      }
    }
  }
}

TEST(GlobalSearch, GoalInsideAClosedBoxIsUnreachable) {
  ObstacleSet box;  // walls 0.3 m thick around a 2 m × 2 m room centred at (7, 7)
  box.rectangles.push_back({{7.0, 8.15}, {2.6, 0.3}, 0.0});
  box.rectangles.push_back({{7.0, 5.85}, {2.6, 0.3}, 0.0});
  box.rectangles.push_back({{5.85, 7.0}, {0.3, 2.6}, 0.0});
  box.rectangles.push_back({{8.15, 7.0}, {0.3, 2.6}, 0.0});
  const World world = makeWorld(rasterize(box, Eigen::Vector2d::Zero(), 0.05, 200, 200));
  const GlobalSearchResult result =
      globalSearch(world, nullptr, {1.0, 1.0}, {7.0, 7.0}, untimedSettings());
  EXPECT_EQ(result.status, GlobalSearchStatus::kUnreachable);
  EXPECT_TRUE(result.paths.empty());
  EXPECT_NE(result.message.find("not connected"), std::string::npos) << result.message;
}

TEST(GlobalSearch, GoalInsideAForbiddenRingIsUnreachable) {
  const World world = freeWorld();
  const Eigen::Vector2d goal(7.0, 7.0);
  const auto ring = [&](const Eigen::Vector2d& p) {
    const double r = (p - goal).norm();
    return r > 0.8 && r < 1.2;
  };
  const GlobalSearchResult result =
      globalSearch(world, nullptr, {1.0, 1.0}, goal, untimedSettings(), ring);
  EXPECT_EQ(result.status, GlobalSearchStatus::kUnreachable);
  EXPECT_TRUE(result.paths.empty());
  EXPECT_NE(result.message.find("forbidden"), std::string::npos) << result.message;
}

TEST(GlobalSearch, BlockedStartOrGoalIsReported) {
  const World world = centralObstacleWorld();
  GlobalSearchResult result =
      globalSearch(world, nullptr, {5.0, 5.0}, {9.0, 9.0}, untimedSettings());
  EXPECT_EQ(result.status, GlobalSearchStatus::kStartBlocked);
  EXPECT_NE(result.message.find("start"), std::string::npos);
  EXPECT_NE(result.message.find("obstacle"), std::string::npos) << result.message;

  result = globalSearch(world, nullptr, {1.0, 1.0}, {11.0, 9.0}, untimedSettings());
  EXPECT_EQ(result.status, GlobalSearchStatus::kGoalBlocked);
  EXPECT_NE(result.message.find("outside"), std::string::npos) << result.message;

  result = globalSearch(world, nullptr, {1.0, 1.0}, {9.0, 9.0}, untimedSettings(),
                        [](const Eigen::Vector2d& p) { return p.x() > 8.5; });
  EXPECT_EQ(result.status, GlobalSearchStatus::kGoalBlocked);
  EXPECT_EQ(toString(result.status), "goal blocked");
}

TEST(GlobalSearch, CorridorCandidatesUseDifferentGaps) {
  const World world = corridorWorld();
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = 0.3;
  const GlobalSearchResult result = globalSearch(world, nullptr, {1.0, 1.0}, {9.0, 9.0}, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_GE(result.paths.size(), 2u);
  const double x0 = crossingX(result.paths[0].waypoints, 5.0);
  const double x1 = crossingX(result.paths[1].waypoints, 5.0);
  const auto gap = [](double x) { return x > 2.0 && x < 3.5 ? 1 : (x > 6.5 && x < 8.0 ? 2 : 0); };
  EXPECT_NE(gap(x0), 0) << x0;
  EXPECT_NE(gap(x1), 0) << x1;
  EXPECT_NE(gap(x0), gap(x1));
  for (const GlobalPath& path : result.paths) {
    expectCollisionFree(world, pointRobot(), path, vec({1.0, 1.0}), vec({9.0, 9.0}));
  }
}

TEST(GlobalSearch, Deterministic) {
  const World world = corridorWorld();
  const auto cost = [](const Eigen::Vector2d& p) {
    return 1.0 + 5.0 * std::exp(-(p - Eigen::Vector2d(7.2, 5.8)).squaredNorm());
  };
  GlobalSearchSettings settings = untimedSettings();
  const GlobalSearchResult a = globalSearch(world, cost, {1.0, 1.0}, {9.0, 9.0}, settings);
  const GlobalSearchResult b = globalSearch(world, cost, {1.0, 1.0}, {9.0, 9.0}, settings);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.paths.size(), b.paths.size());
  EXPECT_EQ(a.expansions, b.expansions);
  for (std::size_t k = 0; k < a.paths.size(); ++k) {
    EXPECT_EQ(a.paths[k].waypoints, b.paths[k].waypoints);
    EXPECT_EQ(a.paths[k].cost, b.paths[k].cost);
    EXPECT_EQ(a.paths[k].signature, b.paths[k].signature);
  }
}

TEST(GlobalSearch, CostIsEvaluatedOncePerCell) {
  const World world = freeWorld();
  long calls = 0;
  const auto counting = [&](const Eigen::Vector2d& p) {
    ++calls;
    return hazardCost(p);
  };
  const GlobalSearchResult result =
      globalSearch(world, counting, {1.0, 5.0}, {9.0, 5.0}, untimedSettings());
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(calls, result.cost_evaluations);
  EXPECT_LE(calls, static_cast<long>(result.grid_width) * result.grid_height);
}

TEST(GlobalSearch, ExhaustedBudgetIsReported) {
  GlobalSearchSettings settings;
  settings.time_budget_s = 1e-9;  // spent before the first budget check (after 64 states)
  const GlobalSearchResult result =
      globalSearch(centralObstacleWorld(), nullptr, {1.0, 1.0}, {9.0, 9.0}, settings);
  EXPECT_EQ(result.status, GlobalSearchStatus::kTimeBudgetExceeded);
  EXPECT_TRUE(result.budget_exhausted);
  EXPECT_TRUE(result.paths.empty());
  EXPECT_NE(result.message.find("budget"), std::string::npos) << result.message;
}

TEST(GlobalSearch, RejectsBadInputs) {
  const World world = freeWorld();
  GlobalSearchSettings settings = untimedSettings();
  settings.resolution_m = 0.0;
  EXPECT_THROW(globalSearch(world, nullptr, {1.0, 1.0}, {9.0, 9.0}, settings),
               std::invalid_argument);
  EXPECT_THROW(
      globalSearch(world, [](const Eigen::Vector2d&) { return 0.5; }, {1.0, 1.0}, {9.0, 9.0}),
      std::invalid_argument);
  EXPECT_THROW(globalSearch(world, nullptr, {std::nan(""), 1.0}, {9.0, 9.0}),
               std::invalid_argument);
}

// Total absolute heading change of the polyline, including the turns from the start heading
// onto the first segment and from the last segment onto the goal heading.
double polylineTurning(const std::vector<Eigen::Vector2d>& polyline, double start_rad,
                       double goal_rad) {
  double previous = start_rad;
  double total = 0.0;
  for (std::size_t m = 1; m < polyline.size(); ++m) {
    const Eigen::Vector2d d = polyline[m] - polyline[m - 1];
    const double heading = std::atan2(d.y(), d.x());
    total += std::abs(std::remainder(heading - previous, 2.0 * kPi));
    previous = heading;
  }
  return total + std::abs(std::remainder(goal_rad - previous, 2.0 * kPi));
}

TEST(GlobalSearch, CarInitialTrajectoryFollowsTheTangents) {
  const World world = centralObstacleWorld();
  GlobalSearchSettings settings = untimedSettings();
  settings.clearance_m = 0.5;
  const GlobalSearchResult result = globalSearch(world, nullptr, {1.0, 5.0}, {9.0, 5.0}, settings);
  ASSERT_TRUE(result.ok()) << result.message;
  const Eigen::VectorXd start_q = vec({1.0, 5.0, 0.3});
  const Eigen::VectorXd goal_q = vec({9.0, 5.0, 2.0 * kPi});  // the same heading as 0
  constexpr int kIntervals = 50;
  constexpr double kSpeed = 0.8;
  for (const GlobalPath& path : result.paths) {
    double total_time = 0.0;
    const Trajectory t =
        initialTrajectoryFromPath(path, start_q, goal_q, kIntervals, kSpeed, &total_time);
    EXPECT_NEAR(total_time, path.length_m / kSpeed, 1e-12);
    EXPECT_NEAR(t.totalTime(), total_time, 1e-12);
    EXPECT_EQ(Eigen::VectorXd(t.q(0)), start_q);
    EXPECT_EQ(Eigen::VectorXd(t.q(kIntervals)).head<2>(), goal_q.head<2>());
    EXPECT_NEAR(std::remainder(t.q(kIntervals)[2] - goal_q[2], 2.0 * kPi), 0.0, 1e-12);
    EXPECT_TRUE(t.qdot(0).isZero(0.0));
    EXPECT_TRUE(t.qdot(kIntervals).isZero(0.0));
    double max_step = 0.0;
    double variation = 0.0;
    for (int i = 1; i <= kIntervals; ++i) {
      const double step = std::abs(t.q(i)[2] - t.q(i - 1)[2]);
      // The first and last steps turn from/to the given start and goal headings.
      if (i > 1 && i < kIntervals) max_step = std::max(max_step, step);
      variation += step;
      if (i < kIntervals) {
        EXPECT_NEAR(t.qdot(i).head<2>().norm(), kSpeed, kSpeedTolerance);
        // Heading along the velocity.
        EXPECT_NEAR(std::atan2(t.qdot(i)[1], t.qdot(i)[0]), std::remainder(t.q(i)[2], 2.0 * kPi),
                    1e-9);
      }
    }
    const double turning = polylineTurning(path.waypoints, start_q[2], goal_q[2]);
    EXPECT_LT(max_step, kMaxHeadingStepRad);
    EXPECT_LE(std::abs(t.q(kIntervals)[2] - t.q(0)[2]), turning + 1e-9);
    EXPECT_LE(variation, turning + 1e-6);
  }
}

TEST(GlobalSearch, PointInitialTrajectoryMatchesThePath) {
  const World world = centralObstacleWorld();
  const GlobalSearchResult result =
      globalSearch(world, nullptr, {1.0, 1.0}, {9.0, 9.0}, untimedSettings());
  ASSERT_TRUE(result.ok()) << result.message;
  const Trajectory t =
      initialTrajectoryFromPath(result.paths[0], vec({1.0, 1.0}), vec({9.0, 9.0}), 40, 1.0);
  EXPECT_EQ(t.configurationDim(), 2);
  EXPECT_NEAR(polylineLength(t), result.paths[0].length_m, 0.05 * result.paths[0].length_m);
  EXPECT_THROW(
      initialTrajectoryFromPath(result.paths[0], vec({1.5, 1.0}), vec({9.0, 9.0}), 40, 1.0),
      std::invalid_argument);
  EXPECT_THROW(
      initialTrajectoryFromPath(result.paths[0], vec({1.0, 1.0}), vec({9.0, 9.0}), 40, 0.0),
      std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
