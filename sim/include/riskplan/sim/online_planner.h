#pragma once
// What the episode runner needs from a planner: a first plan, and after every move (once the
// move's hazard samples are in the GP) a decision to keep or replace the plan.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "riskplan/sim/robot_simulator.h"

namespace riskplan {

struct PlanUpdate {
  bool replanned = false;     // a new plan was computed at this call
  bool plan_usable = true;    // the plan held now passes the dense collision check
  std::string note;           // why a replan was rejected or failed (empty when fine)
  double planning_time_s = 0.0;
  int solver_iterations = 0;
  // The plan now followed, dense and time-stamped, starting at or before the robot's time and
  // ending at the goal.
  std::vector<ReferenceSample> plan;
  bool triggered = false;     // event-triggered replanning fired at this call (sampling planner)
  Eigen::Vector2d trigger_point = Eigen::Vector2d::Zero();  // the x̄ that fired it
};

// Implemented by IncrementalGpmp2Planner and BitStarPlanner (riskplan/optim). States and
// plans are in the world frame, times absolute (s, the episode's clock). A planner is driven
// by one thread: start once, then update after every move.
class OnlinePlanner {
 public:
  virtual ~OnlinePlanner() = default;
  virtual std::string name() const = 0;

  // First plan from the start state. The GP already holds the sample taken at the start.
  virtual PlanUpdate start(const RobotState& state) = 0;

  // After a move: the robot is at state, the GP holds every sample taken so far.
  virtual PlanUpdate update(const RobotState& state) = 0;

  // Absolute time at which the next move ends (iGPMP2: the next support state's time).
  virtual double nextMoveEndTime(const RobotState& state) const = 0;
};

}  // namespace riskplan
