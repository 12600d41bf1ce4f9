// The simulator is the ground truth of execution: a feasible car plan is tracked closely, an
// infeasible one (sideways motion) shows up as tracking error, the point robot follows exactly.

#include <gtest/gtest.h>

#include <cmath>

#include "riskplan/sim/robot_simulator.h"

namespace riskplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

// Car driving a circle of radius R at speed v: θ = ωt + π/2, ω = v/R.
std::vector<ReferenceSample> circleReference(double radius, double speed, double duration) {
  std::vector<ReferenceSample> ref;
  const double omega = speed / radius;
  for (double t = 0.0; t <= duration + 1e-9; t += 0.01) {
    const double a = omega * t;
    ref.push_back({t, vec({radius * std::cos(a), radius * std::sin(a), a + kPi / 2}),
                   vec({-speed * std::sin(a), speed * std::cos(a), omega})});
  }
  return ref;
}

TEST(SampleReference, InterpolatesLinearlyAndClampsAtTheEnds) {
  std::vector<ReferenceSample> ref = {{0.0, vec({0, 0}), vec({1, 0})},
                                      {1.0, vec({1, 2}), vec({1, 0})}};
  EXPECT_NEAR(sampleReference(ref, 0.25).q[1], 0.5, 1e-12);
  EXPECT_NEAR(sampleReference(ref, -1.0).q[0], 0.0, 1e-12);
  EXPECT_NEAR(sampleReference(ref, 5.0).q[0], 1.0, 1e-12);
  EXPECT_THROW(sampleReference({}, 0.0), std::invalid_argument);
}

TEST(RobotSimulator, PointRobotFollowsThePlanExactly) {
  std::vector<ReferenceSample> ref = {{0.0, vec({0, 0}), vec({1, 1})},
                                      {2.0, vec({2, 2}), vec({1, 1})}};
  RobotSimulator sim(RobotType::kPoint, {});
  sim.reset({0.0, vec({0, 0}), vec({1, 1})});
  const auto visited = sim.track(ref, 1.5);
  ASSERT_FALSE(visited.empty());
  EXPECT_NEAR(visited.back().t, 1.5, 1e-12);
  EXPECT_NEAR(visited.back().q[0], 1.5, 1e-12);
  EXPECT_NEAR(visited.back().q[1], 1.5, 1e-12);
}

TEST(RobotSimulator, CarTracksAFeasibleCircleClosely) {
  constexpr double kTrackingTolerance = 0.01;  // m
  const auto ref = circleReference(2.0, 1.0, 6.0);
  RobotSimulator sim(RobotType::kCar, {});
  sim.reset({0.0, ref.front().q, ref.front().q_dot});
  const auto visited = sim.track(ref, 6.0);
  for (const RobotState& s : visited) {
    const ReferenceSample r = sampleReference(ref, s.t);
    ASSERT_LT((s.q.head<2>() - r.q.head<2>()).norm(), kTrackingTolerance) << "t = " << s.t;
  }
  // The executed velocity is the unicycle's: always along the heading.
  const RobotState& last = visited.back();
  EXPECT_NEAR(last.q_dot[1] * std::cos(last.q[2]) - last.q_dot[0] * std::sin(last.q[2]), 0.0,
              1e-12);
}

TEST(RobotSimulator, CarRecoversFromAnInitialOffset) {
  const auto ref = circleReference(3.0, 1.0, 10.0);
  RobotSimulator sim(RobotType::kCar, {});
  RobotState start{0.0, ref.front().q, ref.front().q_dot};
  start.q[0] += 0.3;  // 0.3 m off the plan, sideways to the heading
  sim.reset(start);
  const auto visited = sim.track(ref, 10.0);
  const ReferenceSample r = sampleReference(ref, visited.back().t);
  EXPECT_LT((visited.back().q.head<2>() - r.q.head<2>()).norm(), 0.02);
}

TEST(RobotSimulator, InfeasibleSidewaysPlanShowsAsTrackingError) {
  // Heading θ = 0 but the plan slides along +y: a car cannot do that.
  std::vector<ReferenceSample> ref;
  for (double t = 0.0; t <= 2.0 + 1e-9; t += 0.01) {
    ref.push_back({t, vec({0.0, t, 0.0}), vec({0.0, 1.0, 0.0})});
  }
  RobotSimulator sim(RobotType::kCar, {});
  sim.reset({0.0, vec({0, 0, 0}), vec({0, 0, 0})});
  const auto visited = sim.track(ref, 2.0);
  const ReferenceSample r = sampleReference(ref, 2.0);
  EXPECT_GT((visited.back().q.head<2>() - r.q.head<2>()).norm(), 0.5);
}

TEST(RobotSimulator, SpeedLimitIsRespected) {
  SimulatorSettings settings;
  settings.max_speed = 0.5;
  const auto ref = circleReference(2.0, 1.0, 3.0);
  RobotSimulator sim(RobotType::kCar, settings);
  sim.reset({0.0, ref.front().q, ref.front().q_dot});
  for (const RobotState& s : sim.track(ref, 3.0)) {
    ASSERT_LE(s.q_dot.head<2>().norm(), 0.5 + 1e-12);
  }
}

}  // namespace
}  // namespace riskplan
