#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/signed_distance_field.h"

namespace riskplan {
namespace {

constexpr double kResolution = 0.05;  // m
constexpr int kSize = 200;            // cells per side: a 10 m × 10 m grid
constexpr double kExactTolerance = 1e-9;
constexpr double kFiniteDifferenceStep = 1e-6;  // m
constexpr double kGradientTolerance = 1e-6;     // central differences of a bilinear patch
constexpr double kOneCell = kResolution;        // analytic-vs-grid tolerance
constexpr std::uint32_t kSeed = 20240611;

double circleSignedDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double r) {
  return (p - c).norm() - r;
}

double boxSignedDistance(const Eigen::Vector2d& p, const RectangleObstacle& box) {
  const Eigen::Vector2d q =
      (Eigen::Rotation2Dd(-box.yaw_rad) * (p - box.centre)).cwiseAbs() - 0.5 * box.size;
  return q.cwiseMax(0.0).norm() + std::min(std::max(q.x(), q.y()), 0.0);
}

// Fractional part of the continuous centre coordinate; away from 0 means away from the
// edges between bilinear patches, where the gradient is discontinuous.
double patchFraction(double x, double origin, double res) {
  const double u = (x - origin) / res - 0.5;
  return u - std::floor(u);
}

Eigen::Vector2d centralDifference(const SignedDistanceField& sdf, const Eigen::Vector2d& p) {
  const double h = kFiniteDifferenceStep;
  return Eigen::Vector2d(
      (sdf.distance(p + Eigen::Vector2d(h, 0)) - sdf.distance(p - Eigen::Vector2d(h, 0))) / (2 * h),
      (sdf.distance(p + Eigen::Vector2d(0, h)) - sdf.distance(p - Eigen::Vector2d(0, h))) /
          (2 * h));
}

class CircleSdfTest : public ::testing::Test {
 protected:
  const Eigen::Vector2d centre_{5.02, 4.97};
  static constexpr double kRadius = 1.5;
  SignedDistanceField sdf_ = SignedDistanceField::fromOccupancy(
      rasterize(ObstacleSet{{CircleObstacle{centre_, kRadius}}, {}, {}}, Eigen::Vector2d::Zero(),
                kResolution, kSize, kSize));
};

TEST_F(CircleSdfTest, MatchesAnalyticDistanceWithinOneCell) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> coord(0.3, 9.7);
  int inside = 0;
  int outside = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const double expected = circleSignedDistance(p, centre_, kRadius);
    EXPECT_NEAR(sdf_.distance(p), expected, kOneCell) << "at " << p.transpose();
    (expected < 0 ? inside : outside)++;
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 50);
}

TEST_F(CircleSdfTest, SignIsCorrectAwayFromTheBoundary) {
  EXPECT_LT(sdf_.distance(centre_), -kRadius + kOneCell);
  EXPECT_LT(sdf_.distance(centre_ + Eigen::Vector2d(1.0, 0.3)), 0.0);
  EXPECT_GT(sdf_.distance(centre_ + Eigen::Vector2d(1.6, 0.3)), 0.0);
}

TEST_F(CircleSdfTest, GradientMatchesCentralDifferencesInsidePatches) {
  std::mt19937 rng(kSeed + 1);
  std::uniform_real_distribution<double> coord(0.1, 9.9);
  int checked = 0;
  while (checked < 2000) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const double fx = patchFraction(p.x(), 0.0, kResolution);
    const double fy = patchFraction(p.y(), 0.0, kResolution);
    if (fx < 0.01 || fx > 0.99 || fy < 0.01 || fy > 0.99) continue;
    Eigen::Vector2d gradient;
    sdf_.distance(p, &gradient);
    const Eigen::Vector2d numeric = centralDifference(sdf_, p);
    EXPECT_NEAR(gradient.x(), numeric.x(), kGradientTolerance) << "at " << p.transpose();
    EXPECT_NEAR(gradient.y(), numeric.y(), kGradientTolerance) << "at " << p.transpose();
    ++checked;
  }
}

TEST_F(CircleSdfTest, GradientIsNearlyUnitAndRadialAwayFromTheObstacle) {
  constexpr double kNormTolerance = 0.1;
  constexpr double kMinCosine = 0.98;
  std::mt19937 rng(kSeed + 2);
  std::uniform_real_distribution<double> coord(0.2, 9.8);
  int checked = 0;
  while (checked < 500) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    if (circleSignedDistance(p, centre_, kRadius) < 0.5) continue;
    Eigen::Vector2d gradient;
    sdf_.distance(p, &gradient);
    EXPECT_NEAR(gradient.norm(), 1.0, kNormTolerance) << "at " << p.transpose();
    EXPECT_GT(gradient.normalized().dot((p - centre_).normalized()), kMinCosine)
        << "at " << p.transpose();
    ++checked;
  }
}

TEST(SdfBoxTest, RotatedAndAxisAlignedBoxesMatchAnalyticDistance) {
  const std::vector<RectangleObstacle> boxes = {
      {Eigen::Vector2d(4.0, 6.0), Eigen::Vector2d(3.0, 1.2), 0.4},
      {Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(2.0, 4.0), 0.0},
      {Eigen::Vector2d(6.3, 3.7), Eigen::Vector2d(1.5, 1.5), -2.0},
  };
  std::mt19937 rng(kSeed + 3);
  std::uniform_real_distribution<double> coord(0.3, 9.7);
  for (const auto& box : boxes) {
    const SignedDistanceField sdf = SignedDistanceField::fromOccupancy(
        rasterize(ObstacleSet{{}, {box}, {}}, Eigen::Vector2d::Zero(), kResolution, kSize, kSize));
    int inside = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d p(coord(rng), coord(rng));
      const double expected = boxSignedDistance(p, box);
      EXPECT_NEAR(sdf.distance(p), expected, kOneCell)
          << "box yaw " << box.yaw_rad << " at " << p.transpose();
      if (expected < 0) ++inside;
    }
    EXPECT_GT(inside, 20) << "box yaw " << box.yaw_rad;
  }
}

// Left half occupied: the EDT is exact along rows, so d(x) = x − x_boundary exactly, with the
// zero level on the cell boundary.
TEST(SdfExactTest, HalfPlaneIsExactAndZeroOnTheCellBoundary) {
  constexpr int kWidth = 40;
  constexpr int kHeight = 10;
  constexpr int kFirstFree = 15;
  OccupancyGrid grid(Eigen::Vector2d(-1.0, 2.0), kResolution, kWidth, kHeight);
  for (int iy = 0; iy < kHeight; ++iy) {
    for (int ix = 0; ix < kFirstFree; ++ix) grid.setOccupied(ix, iy, true);
  }
  const SignedDistanceField sdf = SignedDistanceField::fromOccupancy(grid);
  const double boundary_x = -1.0 + kFirstFree * kResolution;
  for (double x = -0.98; x < -1.0 + (kWidth - 0.5) * kResolution; x += 0.0137) {
    const Eigen::Vector2d p(x, 2.23);
    Eigen::Vector2d gradient;
    EXPECT_NEAR(sdf.distance(p, &gradient), x - boundary_x, kExactTolerance) << "x " << x;
    EXPECT_NEAR(gradient.x(), 1.0, kExactTolerance);
    EXPECT_NEAR(gradient.y(), 0.0, kExactTolerance);
  }
  EXPECT_NEAR(sdf.distance(Eigen::Vector2d(boundary_x, 2.31)), 0.0, kExactTolerance);
  EXPECT_NEAR(sdf.cellValue(kFirstFree, 3), 0.5 * kResolution, kExactTolerance);
  EXPECT_NEAR(sdf.cellValue(kFirstFree - 1, 3), -0.5 * kResolution, kExactTolerance);
}

// Exactness of the two-pass transform against brute force over all centres.
TEST(SdfExactTest, CellValuesEqualBruteForceDistances) {
  constexpr int kWidth = 31;
  constexpr int kHeight = 17;
  constexpr double kRes = 0.1;
  std::mt19937 rng(kSeed + 4);
  std::bernoulli_distribution occupied(0.15);
  OccupancyGrid grid(Eigen::Vector2d(0.5, -0.5), kRes, kWidth, kHeight);
  for (int iy = 0; iy < kHeight; ++iy) {
    for (int ix = 0; ix < kWidth; ++ix) grid.setOccupied(ix, iy, occupied(rng));
  }
  const SignedDistanceField sdf = SignedDistanceField::fromOccupancy(grid);
  for (int iy = 0; iy < kHeight; ++iy) {
    for (int ix = 0; ix < kWidth; ++ix) {
      const bool self = grid.occupied(ix, iy);
      double nearest = std::numeric_limits<double>::infinity();
      for (int jy = 0; jy < kHeight; ++jy) {
        for (int jx = 0; jx < kWidth; ++jx) {
          if (grid.occupied(jx, jy) != self) {
            nearest = std::min(nearest, std::hypot(jx - ix, jy - iy) * kRes);
          }
        }
      }
      const double expected = self ? -(nearest - 0.5 * kRes) : nearest - 0.5 * kRes;
      EXPECT_NEAR(sdf.cellValue(ix, iy), expected, kExactTolerance) << ix << ", " << iy;
    }
  }
}

TEST(SdfExactTest, DegenerateGridsAreFiniteWithTheDocumentedValue) {
  OccupancyGrid grid(Eigen::Vector2d::Zero(), 0.5, 6, 8);
  const double diagonal = 0.5 * std::hypot(6.0, 8.0);
  const SignedDistanceField free_sdf = SignedDistanceField::fromOccupancy(grid);
  EXPECT_DOUBLE_EQ(free_sdf.cellValue(2, 3), diagonal);
  Eigen::Vector2d gradient;
  EXPECT_DOUBLE_EQ(free_sdf.distance(Eigen::Vector2d(1.3, 2.2), &gradient), diagonal);
  EXPECT_EQ(gradient, Eigen::Vector2d::Zero());
  for (int iy = 0; iy < 8; ++iy) {
    for (int ix = 0; ix < 6; ++ix) grid.setOccupied(ix, iy, true);
  }
  const SignedDistanceField full_sdf = SignedDistanceField::fromOccupancy(grid);
  EXPECT_DOUBLE_EQ(full_sdf.cellValue(5, 7), -diagonal);
  EXPECT_TRUE(std::isfinite(full_sdf.distance(Eigen::Vector2d(-10.0, 30.0))));
}

TEST(SdfExactTest, SingleCellWideGridInterpolatesAlongTheOtherAxis) {
  const SignedDistanceField sdf(Eigen::Vector2d::Zero(), 1.0, 1, 3, {0.0, 2.0, 6.0});
  Eigen::Vector2d gradient;
  EXPECT_NEAR(sdf.distance(Eigen::Vector2d(0.5, 1.0), &gradient), 1.0, kExactTolerance);
  EXPECT_NEAR(gradient.x(), 0.0, kExactTolerance);
  EXPECT_NEAR(gradient.y(), 2.0, kExactTolerance);
  EXPECT_NEAR(sdf.distance(Eigen::Vector2d(0.5, 2.25)), 5.0, kExactTolerance);
}

class SdfOutsideTest : public ::testing::Test {
 protected:
  static constexpr double kRes = 0.1;
  static constexpr int kWidth = 50;
  static constexpr int kHeight = 40;
  SignedDistanceField sdf_ = SignedDistanceField::fromOccupancy(
      rasterize(ObstacleSet{{CircleObstacle{Eigen::Vector2d(2.0, 1.5), 0.6}}, {}, {}},
                Eigen::Vector2d::Zero(), kRes, kWidth, kHeight));
  // Centre box: [0.05, 4.95] × [0.05, 3.95].
  const Eigen::Vector2d box_min_{0.5 * kRes, 0.5 * kRes};
  const Eigen::Vector2d box_max_{(kWidth - 0.5) * kRes, (kHeight - 0.5) * kRes};
};

TEST_F(SdfOutsideTest, ExtensionMatchesItsFormula) {
  std::mt19937 rng(kSeed + 5);
  std::uniform_real_distribution<double> coord(-3.0, 8.0);
  int outside = 0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const Eigen::Vector2d c = p.cwiseMax(box_min_).cwiseMin(box_max_);
    if (c == p) continue;
    ++outside;
    EXPECT_NEAR(sdf_.distance(p), sdf_.distance(c) - (p - c).norm(), kExactTolerance);
  }
  EXPECT_GT(outside, 300);
}

TEST_F(SdfOutsideTest, ContinuousAcrossTheBorder) {
  constexpr double kEpsilon = 1e-9;
  constexpr double kContinuityTolerance = 1e-7;
  for (double y = -0.5; y < 4.5; y += 0.173) {
    for (const double x : {box_min_.x(), box_max_.x()}) {
      const double inner = sdf_.distance(Eigen::Vector2d(x + (x > 1 ? -kEpsilon : kEpsilon), y));
      const double outer = sdf_.distance(Eigen::Vector2d(x + (x > 1 ? kEpsilon : -kEpsilon), y));
      EXPECT_NEAR(inner, outer, kContinuityTolerance) << x << ", " << y;
    }
  }
  for (double x = -0.5; x < 5.5; x += 0.173) {
    for (const double y : {box_min_.y(), box_max_.y()}) {
      const double inner = sdf_.distance(Eigen::Vector2d(x, y + (y > 1 ? -kEpsilon : kEpsilon)));
      const double outer = sdf_.distance(Eigen::Vector2d(x, y + (y > 1 ? kEpsilon : -kEpsilon)));
      EXPECT_NEAR(inner, outer, kContinuityTolerance) << x << ", " << y;
    }
  }
}

TEST_F(SdfOutsideTest, FiniteAndDecreasingAwayFromTheMap) {
  const std::vector<Eigen::Vector2d> directions = {{1.0, 0.0},  {-1.0, 0.0}, {0.0, 1.0},
                                                   {0.0, -1.0}, {0.6, 0.8},  {-0.8, -0.6}};
  const Eigen::Vector2d middle(2.5, 2.0);
  for (const auto& dir : directions) {
    double previous = std::numeric_limits<double>::infinity();
    for (double t = 2.5; t < 1e4; t *= 1.5) {
      const double d = sdf_.distance(middle + t * dir);
      EXPECT_TRUE(std::isfinite(d));
      EXPECT_LT(d, previous) << "t " << t << " direction " << dir.transpose();
      previous = d;
    }
    EXPECT_LT(previous, -1000.0);
  }
}

TEST_F(SdfOutsideTest, GradientMatchesCentralDifferencesOutside) {
  std::mt19937 rng(kSeed + 6);
  std::uniform_real_distribution<double> coord(-2.0, 7.0);
  int checked = 0;
  while (checked < 500) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const Eigen::Vector2d c = p.cwiseMax(box_min_).cwiseMin(box_max_);
    if ((p - c).norm() < 1e-3) continue;  // skip the border itself
    // The unclamped coordinate must stay away from the bilinear patch edges.
    bool near_edge = false;
    if (c.x() == p.x()) {
      const double f = patchFraction(p.x(), 0.0, kRes);
      near_edge = f < 0.01 || f > 0.99;
    }
    if (c.y() == p.y()) {
      const double f = patchFraction(p.y(), 0.0, kRes);
      near_edge = near_edge || f < 0.01 || f > 0.99;
    }
    if (near_edge) continue;
    Eigen::Vector2d gradient;
    sdf_.distance(p, &gradient);
    const Eigen::Vector2d numeric = centralDifference(sdf_, p);
    EXPECT_NEAR(gradient.x(), numeric.x(), kGradientTolerance) << "at " << p.transpose();
    EXPECT_NEAR(gradient.y(), numeric.y(), kGradientTolerance) << "at " << p.transpose();
    ++checked;
  }
}

TEST(SdfConstructionTest, RejectsBadInput) {
  EXPECT_THROW(SignedDistanceField(Eigen::Vector2d::Zero(), 0.0, 2, 2, {0, 0, 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(SignedDistanceField(Eigen::Vector2d::Zero(), 1.0, 2, 2, {0, 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(SignedDistanceField(Eigen::Vector2d::Zero(), 1.0, 0, 2, {}), std::invalid_argument);
  EXPECT_THROW(SignedDistanceField(Eigen::Vector2d::Zero(), 1.0, 1, 1,
                                   {std::numeric_limits<double>::quiet_NaN()}),
               std::invalid_argument);
  EXPECT_THROW(SignedDistanceField::fromOccupancy(OccupancyGrid()), std::invalid_argument);
  EXPECT_THROW(SignedDistanceField().distance(Eigen::Vector2d::Zero()), std::logic_error);
}

}  // namespace
}  // namespace riskplan
