#pragma once
// Closed-loop execution of a planned trajectory. The point robot is holonomic and follows the
// reference exactly; the car integrates unicycle kinematics (ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω)
// under a tracking controller, so a plan the car cannot follow shows up as tracking error
// instead of being executed as if it were feasible.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "riskplan/core/robot_model.h"
#include "riskplan/optim/online_planner.h"

namespace riskplan {

struct SimulatorSettings {
  double control_period_s = 0.01;
  // Car tracking controller (Kanayama et al. 1990): v = v_r cos e_θ + k_x e_x,
  // ω = ω_r + v_r (k_y e_y + k_θ sin e_θ), errors in the robot frame.
  double gain_x = 2.0;       // 1/s
  double gain_y = 8.0;       // 1/m²
  double gain_theta = 4.0;   // 1/m
  double max_speed = 0.0;    // m/s, 0 = unlimited
  double max_yaw_rate = 0.0; // rad/s, 0 = unlimited
};

// One simulated robot; not thread-safe (track advances its state).
class RobotSimulator {
 public:
  // Throws std::invalid_argument for a non-positive control period.
  RobotSimulator(RobotType type, SimulatorSettings settings);

  // state.q and q_dot of length d (point 2, car 3), world frame, m, rad, m/s, rad/s.
  void reset(const RobotState& state);
  const RobotState& state() const { return state_; }

  // Executes from the current time to t_end, tracking the reference; returns every state
  // visited at the control period (the last one at t_end), not including the current one.
  std::vector<RobotState> track(const std::vector<ReferenceSample>& reference, double t_end);
  // The same, asking keep_going after each state visited: false stops the move there (the
  // safety monitor's interrupt). The states up to the stop are those track() would visit.
  std::vector<RobotState> track(const std::vector<ReferenceSample>& reference, double t_end,
                                const std::function<bool(const RobotState&)>& keep_going);

 private:
  RobotType type_;
  SimulatorSettings settings_;
  RobotState state_;
};

}  // namespace riskplan
