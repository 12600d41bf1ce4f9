// From a checked Scenario to what runs: the world (map or rasterised primitives and its SDF),
// the robot, configurations, the start/goal clearance check and the prior risk.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/format.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/scenario/scenario.h"
#include "scenario_limits.h"

namespace riskplan {
namespace {

using namespace scenario_limits;

void checkPose(const Scenario& scenario, const World& world, const RobotModel& robot,
               const CollisionChecker& checker, const std::string& key, const ScenarioPose& pose) {
  auto fail = [&](const std::string& message) {
    throw ScenarioError(scenario.locate(key), key, message);
  };
  if (!world.bounds.contains(pose.position)) {
    fail("position " + formatPoint(pose.position) + " is outside the world bounds " +
         formatBounds(world.bounds));
  }
  const CollisionReport report = checker.check(robot, {toConfiguration(pose, robot.type())});
  if (!report.inside_bounds) {
    fail("the robot at " + formatPoint(pose.position) + " reaches outside the world bounds " +
         formatBounds(world.bounds) + " (body sphere centred at " +
         formatPoint(report.first_collision_point) + ")");
  }
  if (!report.collision_free) {
    fail("the robot at " + formatPoint(pose.position) +
         " overlaps an obstacle (body sphere centred at " +
         formatPoint(report.first_collision_point) + ", clearance " +
         formatMeasure(report.min_clearance) + " m)");
  }
}

}  // namespace

double priorRisk(const Scenario& s) {
  return RiskMetric(s.risk.cost.metric, s.risk.cost.beta)
      .value(0.0, std::sqrt(s.gp.hyperparameters.signal_variance));
}

double cautiousResolution(const Scenario& s) { return 0.1 * s.gp.hyperparameters.length_scale; }

double executionMargin(const Scenario& s) {
  const RiskMetric metric(s.risk.cost.metric, s.risk.cost.beta);
  return metric.coefficient() * std::sqrt(s.sensor.noise_variance);
}

double cautiousMargin(const Scenario& s) {
  return std::min(executionMargin(s), 0.05 * s.risk.cost.alpha);
}

World buildWorld(const Scenario& scenario) {
  const ScenarioWorld& w = scenario.world;
  OccupancyGrid grid = scenario.map.grid;
  if (grid.width() == 0) {
    const Eigen::Vector2d extent = w.bounds.max - w.bounds.min;
    grid = rasterize(scenario.map.obstacles, w.bounds.min, w.resolution,
                     static_cast<int>(cellsToCover(extent.x(), w.resolution)),
                     static_cast<int>(cellsToCover(extent.y(), w.resolution)));
  }
  return makeWorld(std::move(grid), w.bounds);
}

RobotModel buildRobot(const Scenario& scenario) {
  return RobotModel(scenario.robot.type, scenario.robot.spheres);
}

Eigen::VectorXd toConfiguration(const ScenarioPose& pose, RobotType type) {
  if (type == RobotType::kPoint) return pose.position;
  return Eigen::Vector3d(pose.position.x(), pose.position.y(), pose.heading_rad);
}

void validateScenario(const Scenario& scenario, const World& world) {
  const RobotModel robot = buildRobot(scenario);
  const CollisionChecker checker(world);
  checkPose(scenario, world, robot, checker, "start", scenario.start);
  checkPose(scenario, world, robot, checker, "goal", scenario.goal);
}

}  // namespace riskplan
