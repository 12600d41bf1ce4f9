#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/world.h"

namespace riskplan {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kResolution = 0.05;
constexpr double kOneCell = kResolution;
constexpr std::uint32_t kSeed = 424242;

World circleWorld(const Eigen::Vector2d& centre, double radius) {
  return makeWorld(rasterize(ObstacleSet{{CircleObstacle{centre, radius}}, {}, {}},
                             Eigen::Vector2d::Zero(), kResolution, 200, 200));
}

RobotModel pointRobot(double radius) {
  return RobotModel(RobotType::kPoint, {BodySphere{radius, Eigen::Vector2d::Zero()}});
}

// Brute force: distance from p to every occupied closed square.
double bruteForceDistance(const OccupancyGrid& grid, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (!grid.occupied(ix, iy)) continue;
      const Eigen::Vector2d lo = grid.origin() + grid.resolution() * Eigen::Vector2d(ix, iy);
      const Eigen::Vector2d hi = lo + Eigen::Vector2d::Constant(grid.resolution());
      const Eigen::Vector2d gap = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
      best = std::min(best, gap.norm());
    }
  }
  return best;
}

TEST(CollisionCheckerTest, KnownFreeAndCollidingConfigurations) {
  const World world = circleWorld(Eigen::Vector2d(5.0, 5.0), 1.0);
  const RobotModel robot = pointRobot(0.2);
  const CollisionReport free = checkCollisions(world, robot, {Eigen::Vector2d(5.0, 6.5)});
  EXPECT_TRUE(free.collision_free);
  EXPECT_TRUE(free.inside_bounds);
  EXPECT_EQ(free.first_collision_index, -1);
  EXPECT_NEAR(free.min_clearance, 0.3, kOneCell);

  // 0.1 m from the circle with a 0.2 m radius: overlapping.
  const CollisionReport grazing = checkCollisions(world, robot, {Eigen::Vector2d(5.0, 6.1)});
  EXPECT_FALSE(grazing.collision_free);
  EXPECT_TRUE(grazing.inside_bounds);
  EXPECT_NEAR(grazing.min_clearance, -0.1, kOneCell);

  const CollisionReport centre = checkCollisions(world, robot, {Eigen::Vector2d(5.0, 5.0)});
  EXPECT_FALSE(centre.collision_free);
  EXPECT_NEAR(centre.min_clearance, -0.2, kTolerance);  // inside a square: distance 0
}

TEST(CollisionCheckerTest, ClearanceMatchesTheAnalyticCircleWithinOneCell) {
  const Eigen::Vector2d centre(4.3, 5.6);
  constexpr double kObstacleRadius = 1.2;
  constexpr double kRobotRadius = 0.15;
  const World world = circleWorld(centre, kObstacleRadius);
  const RobotModel robot = pointRobot(kRobotRadius);
  const CollisionChecker checker(world);  // one index for all 2000 checks
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> coord(0.2, 9.8);
  int free = 0;
  int colliding = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const double analytic = std::min(
        std::max((p - centre).norm() - kObstacleRadius, 0.0) - kRobotRadius, kMaxReportedClearance);
    const CollisionReport report = checker.check(robot, {p});
    EXPECT_NEAR(report.min_clearance, analytic, kOneCell) << "at " << p.transpose();
    if (analytic > kOneCell) {
      EXPECT_TRUE(report.collision_free) << "at " << p.transpose();
      ++free;
    }
    if (analytic < -kOneCell) {
      EXPECT_FALSE(report.collision_free) << "at " << p.transpose();
      ++colliding;
    }
  }
  EXPECT_GT(free, 100);
  EXPECT_GT(colliding, 50);
}

TEST(CollisionCheckerTest, DistanceIsExactAgainstBruteForceInsideAndOutsideTheGrid) {
  std::mt19937 rng(kSeed + 1);
  std::bernoulli_distribution occupied(0.02);
  OccupancyGrid grid(Eigen::Vector2d(-1.0, 0.5), 0.1, 40, 30);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) grid.setOccupied(ix, iy, occupied(rng));
  }
  const CollisionChecker checker(makeWorld(grid));
  std::uniform_real_distribution<double> x(-3.0, 5.0);
  std::uniform_real_distribution<double> y(-1.5, 5.5);
  constexpr double kLargeCap = 100.0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d p(x(rng), y(rng));
    EXPECT_NEAR(checker.distanceToOccupied(p, kLargeCap), bruteForceDistance(grid, p), kTolerance)
        << "at " << p.transpose();
  }
  // The cap binds when nothing is that close.
  EXPECT_NEAR(checker.distanceToOccupied(Eigen::Vector2d(50.0, 50.0), 1.0), 1.0, kTolerance);
}

TEST(CollisionCheckerTest, TouchingCountsAsCollision) {
  // Unit cells; the occupied square (5, 5) is [5, 6] × [5, 6].
  OccupancyGrid grid(Eigen::Vector2d::Zero(), 1.0, 10, 10);
  grid.setOccupied(5, 5, true);
  const World world = makeWorld(grid);
  const RobotModel robot = pointRobot(0.5);
  const CollisionReport touching = checkCollisions(world, robot, {Eigen::Vector2d(4.5, 5.5)});
  EXPECT_FALSE(touching.collision_free);
  EXPECT_NEAR(touching.min_clearance, 0.0, kTolerance);
  const CollisionReport clear = checkCollisions(world, robot, {Eigen::Vector2d(4.25, 5.5)});
  EXPECT_TRUE(clear.collision_free);
  EXPECT_NEAR(clear.min_clearance, 0.25, kTolerance);
  // Diagonal to the corner (5, 5): distance √(0.3² + 0.4²) = 0.5.
  const CollisionReport corner = checkCollisions(world, robot, {Eigen::Vector2d(4.7, 4.6)});
  EXPECT_NEAR(corner.min_clearance, 0.0, kTolerance);
}

TEST(CollisionCheckerTest, OutOfBoundsIsNotCollisionFree) {
  const World world = circleWorld(Eigen::Vector2d(5.0, 5.0), 1.0);
  const RobotModel robot = pointRobot(0.2);
  const std::vector<Eigen::VectorXd> path = {Eigen::Vector2d(1.0, 5.0), Eigen::Vector2d(0.5, 5.0),
                                             Eigen::Vector2d(0.1, 5.0), Eigen::Vector2d(-3.0, 5.0)};
  const CollisionReport report = checkCollisions(world, robot, path);
  EXPECT_FALSE(report.inside_bounds);
  EXPECT_FALSE(report.collision_free);
  EXPECT_EQ(report.first_collision_index, 2);  // the disc at x = 0.1 sticks out by 0.1
  EXPECT_NEAR((report.first_collision_point - Eigen::Vector2d(0.1, 5.0)).norm(), 0.0, kTolerance);
  // Clear of the circle the whole way: out-of-bounds alone made it fail.
  EXPECT_GT(report.min_clearance, 2.0);

  // The disc touching the boundary from inside is still in bounds.
  const CollisionReport touching = checkCollisions(world, robot, {Eigen::Vector2d(0.2, 9.8)});
  EXPECT_TRUE(touching.inside_bounds);
  EXPECT_TRUE(touching.collision_free);
}

TEST(CollisionCheckerTest, CarSpheresFollowTheHeading) {
  // Wall cells x ∈ [6, 6.5] over the full height.
  ObstacleSet wall;
  wall.rectangles = {{Eigen::Vector2d(6.25, 5.0), Eigen::Vector2d(0.5, 10.0), 0.0}};
  const World world = makeWorld(rasterize(wall, Eigen::Vector2d::Zero(), kResolution, 200, 200));
  const RobotModel car(RobotType::kCar,
                       {BodySphere{0.2, Eigen::Vector2d::Zero()}, BodySphere{0.2, {0.8, 0.0}}});
  // Centre at x = 5.2: the front sphere reaches x = 6.2 facing the wall, 5.4 facing away.
  const CollisionReport facing = checkCollisions(world, car, {Eigen::Vector3d(5.2, 5.0, 0.0)});
  EXPECT_FALSE(facing.collision_free);
  EXPECT_NEAR((facing.first_collision_point - Eigen::Vector2d(6.0, 5.0)).norm(), 0.0, kTolerance);
  const CollisionReport away = checkCollisions(world, car, {Eigen::Vector3d(5.2, 5.0, M_PI)});
  EXPECT_TRUE(away.collision_free);
  EXPECT_NEAR(away.min_clearance, 6.0 - 5.2 - 0.2, kTolerance);
  const CollisionReport sideways = checkCollisions(world, car, {Eigen::Vector3d(5.2, 5.0, M_PI_2)});
  EXPECT_TRUE(sideways.collision_free);
  EXPECT_NEAR(sideways.min_clearance, 0.6, kTolerance);
}

TEST(CollisionCheckerTest, EmptyWorldReportsTheCap) {
  const World world = makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), kResolution, 200, 200));
  const CollisionReport report =
      checkCollisions(world, pointRobot(0.3), {Eigen::Vector2d(5, 5), Eigen::Vector2d(1, 9)});
  EXPECT_TRUE(report.collision_free);
  EXPECT_EQ(report.min_clearance, kMaxReportedClearance);
  const CollisionReport none = checkCollisions(world, pointRobot(0.3), {});
  EXPECT_TRUE(none.collision_free);
  EXPECT_EQ(none.min_clearance, kMaxReportedClearance);
}

TEST(CollisionCheckerTest, RejectsMalformedConfigurations) {
  const World world = circleWorld(Eigen::Vector2d(5.0, 5.0), 1.0);
  EXPECT_THROW(checkCollisions(world, pointRobot(0.2), {Eigen::Vector3d(1, 1, 0)}),
               std::invalid_argument);
  EXPECT_THROW(checkCollisions(world, pointRobot(0.2), {Eigen::Vector2d(NAN, 1)}),
               std::invalid_argument);
}

TEST(DensifyPolylineTest, SpacingVerticesAndYaw) {
  constexpr double kStep = 0.1;
  const std::vector<Eigen::VectorXd> polyline = {Eigen::Vector3d(0.0, 0.0, 0.0),
                                                 Eigen::Vector3d(1.0, 0.0, 1.0),
                                                 Eigen::Vector3d(1.0, 0.35, -0.5)};
  const std::vector<Eigen::VectorXd> dense = densifyPolyline(polyline, kStep);
  // ⌈1/0.1⌉ = 10 and ⌈0.35/0.1⌉ = 4 pieces, plus the start.
  ASSERT_EQ(dense.size(), 15u);
  for (std::size_t i = 1; i < dense.size(); ++i) {
    EXPECT_LE((dense[i].head<2>() - dense[i - 1].head<2>()).norm(), kStep + kTolerance) << i;
  }
  EXPECT_EQ(dense.front(), polyline[0]);
  EXPECT_EQ(dense[10], polyline[1]);
  EXPECT_EQ(dense.back(), polyline[2]);
  EXPECT_NEAR(dense[5][2], 0.5, kTolerance);               // yaw halfway along the first segment
  EXPECT_NEAR(dense[12][2], 1.0 - 0.5 * 1.5, kTolerance);  // and along the second
  EXPECT_NEAR(dense[12][1], 0.175, kTolerance);
}

TEST(DensifyPolylineTest, EdgeCases) {
  EXPECT_TRUE(densifyPolyline({}, 0.1).empty());
  const std::vector<Eigen::VectorXd> single = {Eigen::Vector2d(1, 2)};
  EXPECT_EQ(densifyPolyline(single, 0.1).size(), 1u);
  // A pure rotation keeps both vertices.
  const std::vector<Eigen::VectorXd> turn = {Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(1, 2, 3)};
  EXPECT_EQ(densifyPolyline(turn, 0.1).size(), 2u);
  EXPECT_THROW(densifyPolyline(single, 0.0), std::invalid_argument);
  EXPECT_THROW(densifyPolyline(single, -1.0), std::invalid_argument);
  const std::vector<Eigen::VectorXd> mixed = {Eigen::Vector2d(0, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_THROW(densifyPolyline(mixed, 0.1), std::invalid_argument);
  const std::vector<Eigen::VectorXd> far = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1e6, 0)};
  EXPECT_THROW(densifyPolyline(far, 1e-3), std::invalid_argument);  // would be 1e9 points
}

TEST(DensifyPolylineTest, DenseCheckCatchesAnObstacleBetweenVertices) {
  const World world = circleWorld(Eigen::Vector2d(5.0, 5.0), 0.5);
  const RobotModel robot = pointRobot(0.1);
  const std::vector<Eigen::VectorXd> straight = {Eigen::Vector2d(2.0, 5.0),
                                                 Eigen::Vector2d(8.0, 5.0)};
  EXPECT_TRUE(checkCollisions(world, robot, straight).collision_free);
  EXPECT_FALSE(checkCollisions(world, robot, densifyPolyline(straight, 0.05)).collision_free);
}

}  // namespace
}  // namespace riskplan
