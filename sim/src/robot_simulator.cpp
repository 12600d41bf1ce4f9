#include "riskplan/sim/robot_simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace riskplan {

namespace {

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

double clampMagnitude(double value, double limit) {
  return limit > 0.0 ? std::clamp(value, -limit, limit) : value;
}

}  // namespace

RobotSimulator::RobotSimulator(RobotType type, SimulatorSettings settings)
    : type_(type), settings_(settings) {
  if (!(settings_.control_period_s > 0.0)) {
    throw std::invalid_argument("SimulatorSettings.control_period_s must be positive");
  }
}

void RobotSimulator::reset(const RobotState& state) { state_ = state; }

std::vector<RobotState> RobotSimulator::track(const std::vector<ReferenceSample>& reference,
                                              double t_end) {
  return track(reference, t_end, {});
}

std::vector<RobotState> RobotSimulator::track(
    const std::vector<ReferenceSample>& reference, double t_end,
    const std::function<bool(const RobotState&)>& keep_going) {
  std::vector<RobotState> visited;
  const double dt_nominal = settings_.control_period_s;
  while (state_.t < t_end - 1e-12) {
    const double dt = std::min(dt_nominal, t_end - state_.t);
    const double t_next = state_.t + dt;
    if (type_ == RobotType::kPoint) {
      // Holonomic and ideal: the point robot is where the plan says.
      const ReferenceSample ref = sampleReference(reference, t_next);
      state_ = {t_next, ref.q, ref.q_dot};
    } else {
      // Controls from the reference at the start of the interval (zero-order hold), then exact
      // unicycle integration over dt (arc of constant curvature).
      const ReferenceSample ref = sampleReference(reference, state_.t);
      const double x = state_.q[0], y = state_.q[1], theta = state_.q[2];
      const double dx = ref.q[0] - x, dy = ref.q[1] - y;
      const double e_x = std::cos(theta) * dx + std::sin(theta) * dy;
      const double e_y = -std::sin(theta) * dx + std::cos(theta) * dy;
      const double e_theta = wrapAngle(ref.q[2] - theta);
      // Reference speed is signed along the reference heading: the plan may reverse.
      const double v_ref = std::cos(ref.q[2]) * ref.q_dot[0] + std::sin(ref.q[2]) * ref.q_dot[1];
      const double omega_ref = ref.q_dot[2];
      double v = v_ref * std::cos(e_theta) + settings_.gain_x * e_x;
      double omega = omega_ref + v_ref * (settings_.gain_y * e_y + settings_.gain_theta * std::sin(e_theta));
      v = clampMagnitude(v, settings_.max_speed);
      omega = clampMagnitude(omega, settings_.max_yaw_rate);
      Eigen::VectorXd q(3);
      if (std::abs(omega) < 1e-9) {
        q << x + v * dt * std::cos(theta), y + v * dt * std::sin(theta), theta;
      } else {
        const double theta_next = theta + omega * dt;
        const double radius = v / omega;
        q << x + radius * (std::sin(theta_next) - std::sin(theta)),
            y - radius * (std::cos(theta_next) - std::cos(theta)), theta_next;
      }
      Eigen::VectorXd q_dot(3);
      q_dot << v * std::cos(q[2]), v * std::sin(q[2]), omega;
      state_ = {t_next, q, q_dot};
    }
    visited.push_back(state_);
    if (keep_going && !keep_going(state_)) break;
  }
  return visited;
}

}  // namespace riskplan
