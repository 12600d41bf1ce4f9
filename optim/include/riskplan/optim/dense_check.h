#pragma once
// The independent dense check of a trajectory (docs/math.md#reference-problem): the
// GP-interpolated path, densified so no body sphere moves more than max_step_m between checks,
// judged by the occupancy grid's CollisionChecker (not by the optimiser's SDF cost), with the
// belief's r_β and the car's slip along it. The optimiser runs it after every solve; the plan
// check and the oracle run it on any trajectory.

#include <Eigen/Core>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/trajectory.h"

namespace riskplan {

struct DenseCheck {
  // After TrajectoryOptimizer::optimize(initial, first_free) it covers the window
  // t ≥ t_{first_free−1}; evaluatePlan covers the whole trajectory.
  bool evaluated = false;
  bool collision_free = false;
  bool inside_bounds = false;
  double min_clearance_m = 0.0;  // capped at ±kMaxReportedClearance (−cap: the plan leaves the world)
  double first_collision_time_s = -1;  // absolute trajectory time, −1 when collision-free
  double path_length_m = 0.0;          // planar, along the dense path
  int num_dense_points = 0;
  bool risk_evaluated = false;  // a RiskCost was available
  double max_risk = 0.0;        // max r_β(ĝ(p)) along the dense path, hazard units
  Eigen::Vector2d max_risk_point = Eigen::Vector2d::Zero();
  // Car: max slip angle atan2(|ẏ cos θ − ẋ sin θ|, |ẋ cos θ + ẏ sin θ|) over dense states with
  // speed ≥ kSlipMinSpeedMps (below it the heading of the velocity is meaningless); 0 otherwise.
  double max_slip_angle_rad = 0.0;

};

constexpr double kSlipMinSpeedMps = 0.1;

// The check of `trajectory`, whose first state is at absolute time time_offset_s. max_step_m ≤ 0
// means half the occupancy resolution; risk_cost may be null (no risk evaluated).
DenseCheck denseCheck(const CollisionChecker& checker, const World& world, const RobotModel& robot,
                      const Trajectory& trajectory, double time_offset_s = 0.0,
                      const RiskCost* risk_cost = nullptr, double max_step_m = 0.0);

// The same with a CollisionChecker built for the call.
DenseCheck evaluatePlan(const World& world, const RobotModel& robot, const Trajectory& trajectory,
                        const RiskCost* risk_cost = nullptr, double max_step_m = 0.0);

}  // namespace riskplan
