// ObstacleFactor and InterpolatedObstacleFactor on the reference world's SDF.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "factor_test_utils.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/signed_distance_field.h"
#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/factors/interpolated_obstacle_factor.h"
#include "riskplan/factors/obstacle_factor.h"

namespace riskplan {
namespace {

using testing::evaluate;
using testing::jacobiansMatchNumeric;

constexpr double kTolerance = 1e-12;
constexpr double kEpsilon = 0.3;   // m
constexpr double kSigmaObs = 0.1;  // m
constexpr double kPi = 3.14159265358979323846;
// Test points keep this far (in cells: 1 mm) from the bilinear patch edges, so the numeric
// steps (≤ 5e-4 m, factor_test_utils.h) stay on one patch.
constexpr double kPatchEdgeMarginCells = 0.02;

class ObstacleFactorTest : public ::testing::Test {
 protected:
  ObstacleFactorTest()
      : sdf_(SignedDistanceField::fromOccupancy(testing::referenceOccupancy())),
        point_(RobotType::kPoint, {BodySphere{0.2, Eigen::Vector2d::Zero()}}),
        car_(RobotType::kCar,
             {BodySphere{0.2, Eigen::Vector2d(-0.3, 0.0)}, BodySphere{0.2, Eigen::Vector2d::Zero()},
              BodySphere{0.25, Eigen::Vector2d(0.3, 0.05)}}) {}

  // True when every sphere centre of q lies at least the margin away from a patch edge
  // (inside the grid; outside it the field is smooth along the clamped axes).
  bool awayFromPatchEdges(const RobotModel& robot, const double* q) const {
    for (int k = 0; k < static_cast<int>(robot.spheres().size()); ++k) {
      const Eigen::Vector2d c = robot.sphereCentre(q, k);
      for (int axis = 0; axis < 2; ++axis) {
        const double u = (c[axis] - sdf_.origin()[axis]) / sdf_.resolution() - 0.5;
        const double frac = u - std::floor(u);
        if (frac < kPatchEdgeMarginCells || frac > 1.0 - kPatchEdgeMarginCells) return false;
      }
    }
    return true;
  }

  // Point on the ray from the obstacle centre at angle a where the hinge of a sphere of
  // radius ρ is exactly at its kink, d(p) = ε + ρ (bisection; d grows along the ray).
  Eigen::Vector2d thresholdPoint(double angle, double radius) const {
    const Eigen::Vector2d centre(5.0, 5.0);
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    double lo = 1.5, hi = 3.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (sdf_.distance(centre + mid * dir) < kEpsilon + radius ? lo : hi) = mid;
    }
    return centre + lo * dir;
  }

  SignedDistanceField sdf_;
  RobotModel point_;
  RobotModel car_;
};

TEST_F(ObstacleFactorTest, ResidualIsHingeOverSigma) {
  const ObstacleFactor<2> factor(sdf_, point_, kEpsilon, kSigmaObs);
  ASSERT_EQ(factor.num_residuals(), 1);
  const double inside[4] = {5.6137, 4.5771, 0.3, -0.2};
  const double far[4] = {1.3137, 8.6271, 0.0, 0.0};
  const Eigen::Vector2d p(inside[0], inside[1]);
  const double expected = (kEpsilon + 0.2 - sdf_.distance(p)) / kSigmaObs;
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(evaluate(factor, {inside}).residuals[0], expected, kTolerance);
  EXPECT_EQ(evaluate(factor, {far}).residuals[0], 0.0);
  const testing::Evaluation e = evaluate(factor, {far});
  for (double j : e.jacobians[0]) EXPECT_EQ(j, 0.0);
}

TEST_F(ObstacleFactorTest, PointJacobiansMatchNumeric) {
  const ObstacleFactor<2> factor(sdf_, point_, kEpsilon, kSigmaObs);
  const std::vector<std::vector<double>> states = {
      {5.6137, 4.5771, 0.3, -0.2},   // inside the obstacle
      {6.2113, 6.3378, 1.0, 1.0},    // in the margin, hinge active
      {1.3137, 8.6271, 0.0, 0.0},    // far: hinge inactive
      {-3.4137, 3.2771, 0.0, 0.0},   // outside the map, continued field active
      {13.3137, 15.7271, 0.0, 0.0},  // outside past a corner, active
      {-0.4137, 6.2771, 0.0, 0.0},   // outside the map, inactive
  };
  for (const auto& x : states) {
    ASSERT_TRUE(awayFromPatchEdges(point_, x.data())) << x[0] << ", " << x[1];
    EXPECT_TRUE(jacobiansMatchNumeric(factor, {x.data()})) << x[0] << ", " << x[1];
  }
  // The outside-the-map points really are active (the field keeps falling off the map).
  EXPECT_GT(evaluate(factor, {states[3].data()}).residuals[0], 0.0);
  EXPECT_GT(evaluate(factor, {states[4].data()}).residuals[0], 0.0);
}

// At the kink e = 0 the two one-sided derivatives differ, so the numeric check is made 1 mm
// either side of it (the numeric steps are ≤ 5e-4 m); exactly at the kink the residual is 0.
TEST_F(ObstacleFactorTest, NearHingeThreshold) {
  const ObstacleFactor<2> factor(sdf_, point_, kEpsilon, kSigmaObs);
  for (const double angle : {0.3137, 2.2, -1.9}) {
    const Eigen::Vector2d kink = thresholdPoint(angle, 0.2);
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    const double at[4] = {kink.x(), kink.y(), 0.0, 0.0};
    EXPECT_NEAR(evaluate(factor, {at}).residuals[0], 0.0, 1e-9);
    for (const double offset : {-1e-3, 1e-3}) {
      const Eigen::Vector2d p = kink + offset * dir;
      const double x[4] = {p.x(), p.y(), 0.1, 0.1};
      ASSERT_TRUE(awayFromPatchEdges(point_, x)) << angle << " " << offset;
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {x})) << angle << " " << offset;
      const double r = evaluate(factor, {x}).residuals[0];
      if (offset < 0.0) {
        EXPECT_GT(r, 0.0);  // closer than ε + ρ: active
      } else {
        EXPECT_EQ(r, 0.0);
      }
    }
  }
}

TEST_F(ObstacleFactorTest, CarJacobiansMatchNumericIncludingHeadingNearPi) {
  const ObstacleFactor<3> factor(sdf_, car_, kEpsilon, kSigmaObs);
  ASSERT_EQ(factor.num_residuals(), 3);
  const std::vector<double> headings = {kPi - 1e-3, -kPi + 1e-3, 0.7137, 3.0 * kPi + 0.2137,
                                        -2.4137};
  const std::vector<Eigen::Vector2d> positions = {
      {6.9137, 5.4271}, {5.3137, 6.1271}, {-3.2137, 3.3271}, {2.3137, 7.9371}};
  int active = 0;
  for (const double theta : headings) {
    for (const Eigen::Vector2d& p : positions) {
      const double x[6] = {p.x(), p.y(), theta, 0.4, -0.1, 0.2};
      if (!awayFromPatchEdges(car_, x)) continue;  // a sphere on a patch edge: skip the probe
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {x})) << p.transpose() << " theta " << theta;
      for (double r : evaluate(factor, {x}).residuals) active += r > 0.0;
    }
  }
  EXPECT_GT(active, 10);  // the probes exercised active hinges, not only zeros
}

TEST_F(ObstacleFactorTest, RejectsBadArguments) {
  EXPECT_THROW(ObstacleFactor<3>(sdf_, point_, kEpsilon, kSigmaObs), std::invalid_argument);
  EXPECT_THROW(ObstacleFactor<2>(sdf_, point_, -0.1, kSigmaObs), std::invalid_argument);
  EXPECT_THROW(ObstacleFactor<2>(sdf_, point_, kEpsilon, 0.0), std::invalid_argument);
  EXPECT_THROW(InterpolatedObstacleFactor<2>(sdf_, point_, kEpsilon, kSigmaObs, 0.2, 0.3),
               std::invalid_argument);
  EXPECT_THROW(InterpolatedObstacleFactor<2>(sdf_, car_, kEpsilon, kSigmaObs, 0.2, 0.1),
               std::invalid_argument);
}

// GPMP2's identity: at constant velocity the interpolated factor equals the plain factor at
// the interpolated configuration x(τ) = [q_i + vτ; v].
TEST_F(ObstacleFactorTest, InterpolatedEqualsPlainAtConstantVelocity) {
  const double dt = 0.2041;
  const double v[3] = {2.1, 1.4, -0.9};
  const double a[6] = {6.3, 5.2, 2.9, v[0], v[1], v[2]};
  const double b[6] = {a[0] + v[0] * dt, a[1] + v[1] * dt, a[2] + v[2] * dt, v[0], v[1], v[2]};
  const ObstacleFactor<3> plain(sdf_, car_, kEpsilon, kSigmaObs);
  for (const double tau : {0.0, 0.034, 0.1, 0.17, dt}) {
    const InterpolatedObstacleFactor<3> interpolated(sdf_, car_, kEpsilon, kSigmaObs, dt, tau);
    const double x_tau[6] = {
        a[0] + v[0] * tau, a[1] + v[1] * tau, a[2] + v[2] * tau, v[0], v[1], v[2]};
    const testing::Evaluation e_interp = evaluate(interpolated, {a, b});
    const testing::Evaluation e_plain = evaluate(plain, {x_tau});
    double total = 0.0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(e_interp.residuals[k], e_plain.residuals[k], 1e-9) << "tau " << tau;
      total += e_plain.residuals[k];
    }
    EXPECT_GT(total, 0.0);  // near the obstacle: a non-trivial comparison
  }
}

TEST_F(ObstacleFactorTest, InterpolatedJacobiansMatchNumeric) {
  const double dt = 0.2041;
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> point_pairs = {
      {{5.6137, 4.5771, 0.3, -0.2}, {5.7371, 4.6013, 0.4, 0.1}},   // inside
      {{6.2113, 6.3378, 1.0, 1.0}, {6.4171, 6.5213, 1.1, 0.9}},    // margin
      {{-3.4137, 3.2771, 0.2, 0.0}, {-3.3711, 3.3013, 0.1, 0.1}},  // off the map
  };
  for (const double tau : {0.034, 0.102, 0.17}) {
    const InterpolatedObstacleFactor<2> factor(sdf_, point_, kEpsilon, kSigmaObs, dt, tau);
    for (const auto& [a, b] : point_pairs) {
      double q[2];
      gpInterpolateConfiguration(factor.coefficients(), 2, a.data(), b.data(), q);
      const double x_tau[4] = {q[0], q[1], 0.0, 0.0};
      if (!awayFromPatchEdges(point_, x_tau)) continue;
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {a.data(), b.data()})) << "tau " << tau;
    }
  }
  for (const double theta : {kPi - 1e-3, -kPi + 1e-3, 0.7137}) {
    const double a[6] = {6.9137, 5.4271, theta, -0.4, 0.3, 0.5};
    const double b[6] = {6.8371, 5.5013, theta + 0.05, -0.3, 0.4, 0.2};
    for (const double tau : {0.034, 0.102}) {
      const InterpolatedObstacleFactor<3> factor(sdf_, car_, kEpsilon, kSigmaObs, dt, tau);
      double q[3];
      gpInterpolateConfiguration(factor.coefficients(), 3, a, b, q);
      const double x_tau[6] = {q[0], q[1], q[2], 0.0, 0.0, 0.0};
      if (!awayFromPatchEdges(car_, x_tau)) continue;
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {a, b})) << "theta " << theta << " tau " << tau;
    }
  }
}

TEST_F(ObstacleFactorTest, InterpolatedHandlesMissingJacobianBlock) {
  const double dt = 0.2;
  const InterpolatedObstacleFactor<2> factor(sdf_, point_, kEpsilon, kSigmaObs, dt, 0.07);
  const double a[4] = {5.6137, 4.5771, 0.3, -0.2};
  const double b[4] = {5.7371, 4.6013, 0.4, 0.1};
  const testing::Evaluation full = evaluate(factor, {a, b});
  const double* blocks[2] = {a, b};
  double r[1];
  double j1[4];
  double* jacobians[2] = {nullptr, j1};
  ASSERT_TRUE(factor.Evaluate(blocks, r, jacobians));
  EXPECT_EQ(r[0], full.residuals[0]);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(j1[j], full.jacobians[1][j]);
}

}  // namespace
}  // namespace riskplan
