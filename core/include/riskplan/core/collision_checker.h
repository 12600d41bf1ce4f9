#pragma once
// Independent dense collision check: judges a path against the occupancy grid itself (each
// occupied cell a solid square), not against the SDF the planners optimise, so a planner
// cannot pass its own exam by an interpolation artefact.

#include <Eigen/Core>
#include <vector>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"

namespace riskplan {

struct CollisionReport {
  bool collision_free = true;  // every sphere clear of every occupied cell, inside bounds
  bool inside_bounds = true;   // every sphere disc inside the world bounds
  // min over configurations and spheres of (distance from centre to nearest occupied
  // square − radius), m; capped at kMaxReportedClearance when nothing is that close.
  double min_clearance = 0.0;
  int first_collision_index = -1;  // index into the configurations, −1 if none
  Eigen::Vector2d first_collision_point = Eigen::Vector2d::Zero();
};

constexpr double kMaxReportedClearance = 5.0;  // m

// configurations: each of length robot.configurationDim(). Checks exactly the given
// configurations; use densifyPolyline (or GP interpolation) to make them dense.
CollisionReport checkCollisions(const World& world, const RobotModel& robot,
                                const std::vector<Eigen::VectorXd>& configurations);

// Linear resampling of a polyline of configurations so that consecutive positions are at
// most max_step_m apart (yaw interpolated linearly, as in the trajectory representation).
std::vector<Eigen::VectorXd> densifyPolyline(const std::vector<Eigen::VectorXd>& configurations,
                                             double max_step_m);

}  // namespace riskplan
