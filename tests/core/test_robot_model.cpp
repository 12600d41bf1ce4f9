#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "riskplan/core/robot_model.h"

namespace riskplan {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kFiniteDifferenceStep = 1e-6;
constexpr double kJacobianTolerance = 1e-8;

// Row-major 2×d Jacobian of sphereCentre by central differences.
std::vector<double> numericJacobian(const RobotModel& robot, const Eigen::VectorXd& q, int k) {
  const int d = robot.configurationDim();
  std::vector<double> jac(2 * d);
  for (int j = 0; j < d; ++j) {
    Eigen::VectorXd plus = q;
    Eigen::VectorXd minus = q;
    plus[j] += kFiniteDifferenceStep;
    minus[j] -= kFiniteDifferenceStep;
    const Eigen::Vector2d diff =
        (robot.sphereCentre(plus.data(), k) - robot.sphereCentre(minus.data(), k)) /
        (2 * kFiniteDifferenceStep);
    jac[j] = diff.x();
    jac[d + j] = diff.y();
  }
  return jac;
}

void expectJacobianMatchesNumeric(const RobotModel& robot, const Eigen::VectorXd& q) {
  const int d = robot.configurationDim();
  for (int k = 0; k < static_cast<int>(robot.spheres().size()); ++k) {
    std::vector<double> analytic(2 * d, -99.0);
    const Eigen::Vector2d with_jacobian = robot.sphereCentre(q.data(), k, analytic.data());
    const Eigen::Vector2d without = robot.sphereCentre(q.data(), k);
    EXPECT_NEAR((with_jacobian - without).norm(), 0.0, kTolerance);
    const std::vector<double> numeric = numericJacobian(robot, q, k);
    for (int i = 0; i < 2 * d; ++i) {
      EXPECT_NEAR(analytic[i], numeric[i], kJacobianTolerance)
          << "sphere " << k << " entry " << i << " at q = " << q.transpose();
    }
  }
}

TEST(RobotModelTest, ParsesAndPrintsTypes) {
  EXPECT_EQ(parseRobotType("point"), RobotType::kPoint);
  EXPECT_EQ(parseRobotType("car"), RobotType::kCar);
  EXPECT_EQ(toString(RobotType::kPoint), "point");
  EXPECT_EQ(toString(RobotType::kCar), "car");
  EXPECT_THROW(parseRobotType("Car"), std::invalid_argument);
  EXPECT_THROW(parseRobotType(""), std::invalid_argument);
}

TEST(RobotModelTest, ValidatesSpheres) {
  EXPECT_THROW(RobotModel(RobotType::kPoint, {}), std::invalid_argument);
  EXPECT_THROW(RobotModel(RobotType::kPoint, {BodySphere{0.0, Eigen::Vector2d::Zero()}}),
               std::invalid_argument);
  EXPECT_THROW(RobotModel(RobotType::kCar, {BodySphere{0.2, {0, 0}}, BodySphere{-0.1, {1, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(RobotModel(RobotType::kCar, {BodySphere{0.2, {NAN, 0}}}), std::invalid_argument);
  const RobotModel robot(RobotType::kPoint, {BodySphere{0.2, Eigen::Vector2d::Zero()}});
  const double q[2] = {0, 0};
  EXPECT_THROW(robot.sphereCentre(q, 1), std::out_of_range);
  EXPECT_THROW(robot.sphereCentre(q, -1), std::out_of_range);
}

TEST(RobotModelTest, DimensionsAndBoundingRadius) {
  const RobotModel point(RobotType::kPoint, {BodySphere{0.3, Eigen::Vector2d::Zero()}});
  EXPECT_EQ(point.configurationDim(), 2);
  EXPECT_EQ(point.stateDim(), 4);
  EXPECT_NEAR(point.boundingRadius(), 0.3, kTolerance);
  const RobotModel car(RobotType::kCar, {BodySphere{0.25, {0.4, 0.0}}, BodySphere{0.2, {-0.3, 0.4}},
                                         BodySphere{0.5, {0.0, 0.0}}});
  EXPECT_EQ(car.configurationDim(), 3);
  EXPECT_EQ(car.stateDim(), 6);
  EXPECT_NEAR(car.boundingRadius(), 0.7, kTolerance);  // |(−0.3, 0.4)| + 0.2
}

TEST(RobotModelTest, PointCentresAndJacobian) {
  const RobotModel robot(RobotType::kPoint,
                         {BodySphere{0.2, Eigen::Vector2d::Zero()}, BodySphere{0.1, {0.5, -0.25}}});
  const Eigen::Vector2d q(1.5, -2.0);
  EXPECT_NEAR((robot.sphereCentre(q.data(), 0) - q).norm(), 0.0, kTolerance);
  EXPECT_NEAR((robot.sphereCentre(q.data(), 1) - Eigen::Vector2d(2.0, -2.25)).norm(), 0.0,
              kTolerance);
  double jac[4];
  robot.sphereCentre(q.data(), 1, jac);
  EXPECT_EQ(jac[0], 1.0);
  EXPECT_EQ(jac[1], 0.0);
  EXPECT_EQ(jac[2], 0.0);
  EXPECT_EQ(jac[3], 1.0);
  expectJacobianMatchesNumeric(robot, q);
}

TEST(RobotModelTest, CarCentresRotateWithHeading) {
  const RobotModel robot(RobotType::kCar,
                         {BodySphere{0.2, {1.0, 0.0}}, BodySphere{0.2, {0.0, 0.5}}});
  const Eigen::Vector3d heading_north(2.0, 3.0, M_PI_2);
  EXPECT_NEAR((robot.sphereCentre(heading_north.data(), 0) - Eigen::Vector2d(2.0, 4.0)).norm(), 0.0,
              kTolerance);
  EXPECT_NEAR((robot.sphereCentre(heading_north.data(), 1) - Eigen::Vector2d(1.5, 3.0)).norm(), 0.0,
              kTolerance);
  const Eigen::Vector3d heading_west(2.0, 3.0, M_PI);
  EXPECT_NEAR((robot.sphereCentre(heading_west.data(), 0) - Eigen::Vector2d(1.0, 3.0)).norm(), 0.0,
              kTolerance);
  EXPECT_NEAR((robot.sphereCentre(heading_west.data(), 1) - Eigen::Vector2d(2.0, 2.5)).norm(), 0.0,
              kTolerance);
  // θ is not wrapped: θ + 2π gives the same centres.
  const Eigen::Vector3d wrapped(2.0, 3.0, M_PI + 2 * M_PI);
  EXPECT_NEAR((robot.sphereCentre(wrapped.data(), 0) - Eigen::Vector2d(1.0, 3.0)).norm(), 0.0,
              1e-9);
}

TEST(RobotModelTest, CarJacobianMatchesCentralDifferencesIncludingNearPi) {
  const RobotModel robot(RobotType::kCar,
                         {BodySphere{0.25, {0.6, 0.0}}, BodySphere{0.2, {-0.4, 0.3}},
                          BodySphere{0.3, Eigen::Vector2d::Zero()}});
  const std::vector<double> headings = {0.0,         0.7,          -2.1, M_PI, -M_PI,
                                        M_PI - 1e-4, -M_PI + 1e-4, 3.5,  -4.0, 2 * M_PI + 0.3};
  for (const double theta : headings) {
    expectJacobianMatchesNumeric(robot, Eigen::Vector3d(-1.2, 0.8, theta));
  }
}

TEST(RobotModelTest, CarJacobianThetaColumnIsHandComputed) {
  const RobotModel robot(RobotType::kCar, {BodySphere{0.2, {1.0, 0.0}}});
  const Eigen::Vector3d q(0.0, 0.0, 0.0);
  double jac[6];
  robot.sphereCentre(q.data(), 0, jac);
  // ∂/∂θ of (cos θ, sin θ) at 0 is (0, 1).
  EXPECT_NEAR(jac[2], 0.0, kTolerance);
  EXPECT_NEAR(jac[5], 1.0, kTolerance);
  EXPECT_EQ(jac[0], 1.0);
  EXPECT_EQ(jac[4], 1.0);
  EXPECT_EQ(jac[1], 0.0);
  EXPECT_EQ(jac[3], 0.0);
}

}  // namespace
}  // namespace riskplan
