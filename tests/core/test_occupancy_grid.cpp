#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "riskplan/core/occupancy_grid.h"

namespace riskplan {
namespace {

constexpr double kTolerance = 1e-12;

using Cell = std::pair<int, int>;

std::set<Cell> occupiedCells(const OccupancyGrid& grid) {
  std::set<Cell> cells;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (grid.occupied(ix, iy)) cells.insert({ix, iy});
    }
  }
  return cells;
}

OccupancyGrid unitGrid(const ObstacleSet& obstacles) {
  return rasterize(obstacles, Eigen::Vector2d::Zero(), 1.0, 10, 10);
}

TEST(OccupancyGridTest, GeometryAndCellCentres) {
  OccupancyGrid grid(Eigen::Vector2d(-1.0, 2.0), 0.1, 20, 10);
  EXPECT_EQ(grid.width(), 20);
  EXPECT_EQ(grid.height(), 10);
  EXPECT_FALSE(grid.occupied(19, 9));
  grid.setOccupied(19, 9, true);
  EXPECT_TRUE(grid.occupied(19, 9));
  EXPECT_NEAR(grid.cellCentre(0, 0).x(), -0.95, kTolerance);
  EXPECT_NEAR(grid.cellCentre(0, 0).y(), 2.05, kTolerance);
  EXPECT_NEAR(grid.cellCentre(19, 9).x(), 0.95, kTolerance);
  EXPECT_NEAR(grid.cellCentre(19, 9).y(), 2.95, kTolerance);
}

TEST(OccupancyGridTest, RejectsBadGeometry) {
  EXPECT_THROW(OccupancyGrid(Eigen::Vector2d::Zero(), 0.0, 2, 2), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(Eigen::Vector2d::Zero(), -1.0, 2, 2), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(Eigen::Vector2d::Zero(), 1.0, 0, 2), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(Eigen::Vector2d::Zero(), 1.0, 2, -1), std::invalid_argument);
}

// Centres (i + ½, j + ½) within 1.2 of (5, 5): the four at offset (±½, ±½) only (|·| = 0.71;
// the next ring is at 1.58).
TEST(RasterizeTest, CircleMarksExactlyTheCentresInside) {
  const std::set<Cell> expected = {{4, 4}, {5, 4}, {4, 5}, {5, 5}};
  EXPECT_EQ(occupiedCells(unitGrid({{CircleObstacle{Eigen::Vector2d(5, 5), 1.2}}, {}, {}})),
            expected);
  EXPECT_EQ(occupiedCells(unitGrid({{CircleObstacle{Eigen::Vector2d(5, 5), 1.6}}, {}, {}})).size(),
            12u);
}

TEST(RasterizeTest, AxisAlignedRectangleIncludesCentresOnItsBoundary) {
  // x ∈ [0.5, 3.5], y ∈ [2.5, 3.5]: centres with ix 0..3, iy 2..3, the outer ones on the edge.
  const auto cells = occupiedCells(
      unitGrid({{}, {RectangleObstacle{Eigen::Vector2d(2, 3), Eigen::Vector2d(3, 1), 0.0}}, {}}));
  std::set<Cell> expected;
  for (int ix = 0; ix <= 3; ++ix) {
    for (int iy = 2; iy <= 3; ++iy) expected.insert({ix, iy});
  }
  EXPECT_EQ(cells, expected);
}

TEST(RasterizeTest, RotatedRectangle) {
  // A 2×2 square turned by 45° is the diamond |x − 5| + |y − 5| ≤ √2: only the centres at
  // (±½, ±½) fit; (±1.5, ±0.5) has L1 norm 2.
  const std::set<Cell> expected = {{4, 4}, {5, 4}, {4, 5}, {5, 5}};
  EXPECT_EQ(
      occupiedCells(unitGrid(
          {{}, {RectangleObstacle{Eigen::Vector2d(5, 5), Eigen::Vector2d(2, 2), M_PI / 4}}, {}})),
      expected);
  // A long thin bar along the diagonal y = x covers the diagonal cells and not the corners.
  const auto bar = unitGrid(
      {{}, {RectangleObstacle{Eigen::Vector2d(5, 5), Eigen::Vector2d(14, 0.4), M_PI / 4}}, {}});
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(bar.occupied(i, i)) << i;
  EXPECT_FALSE(bar.occupied(0, 9));
  EXPECT_FALSE(bar.occupied(9, 0));
  EXPECT_FALSE(bar.occupied(3, 4));
}

TEST(RasterizeTest, TrianglePolygonEitherOrientation) {
  // x + y ≤ 4 with centres (i + ½, j + ½): i + j ≤ 3, ten cells; i + j = 3 lies on the edge.
  const std::vector<Eigen::Vector2d> ccw = {{0, 0}, {4, 0}, {0, 4}};
  const std::vector<Eigen::Vector2d> cw = {{0, 0}, {0, 4}, {4, 0}};
  std::set<Cell> expected;
  for (int ix = 0; ix < 10; ++ix) {
    for (int iy = 0; iy < 10; ++iy) {
      if (ix + iy <= 3) expected.insert({ix, iy});
    }
  }
  EXPECT_EQ(occupiedCells(unitGrid({{}, {}, {PolygonObstacle{ccw}}})), expected);
  EXPECT_EQ(occupiedCells(unitGrid({{}, {}, {PolygonObstacle{cw}}})), expected);
}

TEST(RasterizeTest, ConcavePolygonLeavesItsNotchFree) {
  // U shape: [1, 8] × [1, 8] minus the notch [3, 6] × [3, 8].
  const std::vector<Eigen::Vector2d> u = {{1, 1}, {8, 1}, {8, 8}, {6, 8},
                                          {6, 3}, {3, 3}, {3, 8}, {1, 8}};
  const OccupancyGrid grid = unitGrid({{}, {}, {PolygonObstacle{u}}});
  EXPECT_TRUE(grid.occupied(1, 1));
  EXPECT_TRUE(grid.occupied(7, 7));
  EXPECT_TRUE(grid.occupied(1, 7));
  EXPECT_TRUE(grid.occupied(4, 1));
  EXPECT_FALSE(grid.occupied(4, 4));
  EXPECT_FALSE(grid.occupied(4, 7));
  EXPECT_FALSE(grid.occupied(0, 0));
  EXPECT_FALSE(grid.occupied(8, 8));
  EXPECT_EQ(occupiedCells(grid).size(), 7u * 7u - 3u * 5u);
}

// rasterize only visits each primitive's bounding box; it must agree with testing every
// centre, including for primitives that stick out of the grid.
TEST(RasterizeTest, AgreesWithContainsAtEveryCentre) {
  ObstacleSet obstacles;
  obstacles.circles = {{Eigen::Vector2d(0.1, 0.2), 1.3}, {Eigen::Vector2d(3.3, 2.1), 0.7}};
  obstacles.rectangles = {{Eigen::Vector2d(4.6, 4.0), Eigen::Vector2d(3.0, 0.5), 0.3},
                          {Eigen::Vector2d(-0.2, 4.5), Eigen::Vector2d(1.0, 2.0), -1.0}};
  obstacles.polygons = {PolygonObstacle{{{2.0, 3.0}, {3.1, 4.9}, {1.2, 5.3}, {1.7, 4.2}}}};
  const OccupancyGrid grid = rasterize(obstacles, Eigen::Vector2d(-0.5, 0.0), 0.07, 80, 90);
  int occupied = 0;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      EXPECT_EQ(grid.occupied(ix, iy), obstacles.contains(grid.cellCentre(ix, iy)))
          << ix << ", " << iy;
      occupied += grid.occupied(ix, iy);
    }
  }
  EXPECT_GT(occupied, 500);
}

TEST(RasterizeTest, RejectsBadPrimitives) {
  EXPECT_THROW(unitGrid({{CircleObstacle{Eigen::Vector2d(1, 1), -0.5}}, {}, {}}),
               std::invalid_argument);
  EXPECT_THROW(
      unitGrid({{}, {RectangleObstacle{Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), 0}}, {}}),
      std::invalid_argument);
  EXPECT_THROW(unitGrid({{}, {}, {PolygonObstacle{{{0, 0}, {1, 1}}}}}), std::invalid_argument);
}

TEST(ObstacleSetTest, ContainsIsExactForEachPrimitive) {
  constexpr double kJust = 1e-9;
  ObstacleSet circle{{CircleObstacle{Eigen::Vector2d(1, 2), 0.5}}, {}, {}};
  EXPECT_TRUE(circle.contains(Eigen::Vector2d(1.5, 2.0)));  // on the boundary
  EXPECT_TRUE(circle.contains(Eigen::Vector2d(1.0, 2.5 - kJust)));
  EXPECT_FALSE(circle.contains(Eigen::Vector2d(1.0, 2.5 + kJust)));

  // 4 × 2 rectangle at (0, 0) turned by 90°: |x| ≤ 1, |y| ≤ 2.
  ObstacleSet rect{
      {}, {RectangleObstacle{Eigen::Vector2d::Zero(), Eigen::Vector2d(4, 2), M_PI_2}}, {}};
  EXPECT_TRUE(rect.contains(Eigen::Vector2d(0.99, 1.99)));
  EXPECT_FALSE(rect.contains(Eigen::Vector2d(1.01, 0.0)));
  EXPECT_FALSE(rect.contains(Eigen::Vector2d(0.0, 2.01)));
  EXPECT_FALSE(rect.contains(Eigen::Vector2d(1.5, 0.0)));  // inside only if it were unrotated

  ObstacleSet square{{}, {}, {PolygonObstacle{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}}};
  EXPECT_TRUE(square.contains(Eigen::Vector2d(1, 1)));
  EXPECT_TRUE(square.contains(Eigen::Vector2d(2, 1)));  // on an edge
  EXPECT_TRUE(square.contains(Eigen::Vector2d(0, 0)));  // on a vertex
  EXPECT_FALSE(square.contains(Eigen::Vector2d(2 + kJust, 1)));
  EXPECT_FALSE(square.contains(Eigen::Vector2d(-1, 0)));  // ray through two vertices
  EXPECT_FALSE(square.contains(Eigen::Vector2d(3, 2)));

  EXPECT_FALSE(ObstacleSet{}.contains(Eigen::Vector2d::Zero()));
}

}  // namespace
}  // namespace riskplan
