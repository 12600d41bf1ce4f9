#include "riskplan/optim/trajectory.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "riskplan/factors/gp_motion_model.h"

namespace riskplan {
namespace {

// The representative of angle nearest to reference (θ is unwrapped along a trajectory).
double unwrapNear(double angle_rad, double reference_rad) {
  constexpr double kTwoPi = 6.28318530717958647692;
  return reference_rad + std::remainder(angle_rad - reference_rad, kTwoPi);
}

}  // namespace

Trajectory::Trajectory(int configuration_dim, int num_intervals, double dt_s)
    : d_(configuration_dim), num_intervals_(num_intervals), dt_s_(dt_s) {
  if (configuration_dim != 2 && configuration_dim != 3) {
    throw std::invalid_argument(
        "Trajectory: configuration_dim = " + std::to_string(configuration_dim) + " must be 2 or 3");
  }
  if (num_intervals < 1) {
    throw std::invalid_argument("Trajectory: num_intervals = " + std::to_string(num_intervals) +
                                " must be at least 1");
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("Trajectory: dt_s = " + formatNumber(dt_s) +
                                " must be positive and finite");
  }
  data_.assign(static_cast<std::size_t>(num_intervals + 1) * 2 * configuration_dim, 0.0);
}

void Trajectory::setState(int i, const Eigen::VectorXd& x) {
  if (i < 0 || i > num_intervals_) {
    throw std::invalid_argument("Trajectory::setState: index " + std::to_string(i) +
                                " outside [0, " + std::to_string(num_intervals_) + "]");
  }
  if (x.size() != 2 * d_) {
    throw std::invalid_argument("Trajectory::setState: state has length " +
                                std::to_string(x.size()) + ", expected " + std::to_string(2 * d_));
  }
  std::copy_n(x.data(), 2 * d_, state(i));
}

Eigen::VectorXd Trajectory::interpolate(double t_s) const {
  if (data_.empty()) throw std::invalid_argument("Trajectory::interpolate: empty trajectory");
  const double t = std::clamp(t_s, 0.0, totalTime());
  const int i = std::min(static_cast<int>(std::floor(t / dt_s_)), num_intervals_ - 1);
  const double tau = std::clamp(t - i * dt_s_, 0.0, dt_s_);
  Eigen::VectorXd x(2 * d_);
  gpInterpolateState(gpInterpolationCoefficients(tau, dt_s_), d_, state(i), state(i + 1), x.data());
  return x;
}

Trajectory straightLineTrajectory(const Eigen::VectorXd& start_q, const Eigen::VectorXd& goal_q,
                                  int num_intervals, double total_time_s,
                                  double perpendicular_offset_m) {
  const int d = static_cast<int>(start_q.size());
  if (goal_q.size() != d) {
    throw std::invalid_argument("straightLineTrajectory: start has length " + std::to_string(d) +
                                ", goal has length " + std::to_string(goal_q.size()));
  }
  if (!start_q.allFinite() || !goal_q.allFinite()) {
    throw std::invalid_argument("straightLineTrajectory: start and goal must be finite");
  }
  if (!(total_time_s > 0.0) || !std::isfinite(total_time_s)) {
    throw std::invalid_argument("straightLineTrajectory: total_time_s = " +
                                formatNumber(total_time_s) + " must be positive");
  }
  if (!std::isfinite(perpendicular_offset_m)) {
    throw std::invalid_argument("straightLineTrajectory: perpendicular_offset_m must be finite");
  }
  if (num_intervals < 1) {
    throw std::invalid_argument("straightLineTrajectory: num_intervals = " +
                                std::to_string(num_intervals) + " must be at least 1");
  }
  Trajectory trajectory(d, num_intervals, total_time_s / num_intervals);

  const Eigen::Vector2d delta = goal_q.head<2>() - start_q.head<2>();
  const double length = delta.norm();
  const Eigen::Vector2d normal = length > 0.0
                                     ? Eigen::Vector2d(-delta.y() / length, delta.x() / length)
                                     : Eigen::Vector2d(0.0, 0.0);
  const double heading =
      length > 0.0 ? unwrapNear(std::atan2(delta.y(), delta.x()), start_q[d - 1]) : start_q[d - 1];
  constexpr double kPi = 3.14159265358979323846;

  trajectory.q(0) = start_q;
  trajectory.q(num_intervals) = goal_q;
  for (int i = 1; i < num_intervals; ++i) {
    const double s = static_cast<double>(i) / num_intervals;
    auto q = trajectory.q(i);
    auto qdot = trajectory.qdot(i);
    q.head<2>() =
        start_q.head<2>() + s * delta + perpendicular_offset_m * std::sin(kPi * s) * normal;
    qdot.head<2>() = delta / total_time_s +
                     perpendicular_offset_m * kPi / total_time_s * std::cos(kPi * s) * normal;
    if (d == 3) {
      q[2] = heading;
      qdot[2] = 0.0;
    }
  }
  // The goal's heading on the branch the line arrives on: a wound start would otherwise end
  // with a spin of 2πk in the last interval.
  if (d == 3 && num_intervals > 1) trajectory.q(num_intervals)[2] = unwrapNear(goal_q[2], heading);
  return trajectory;
}

Trajectory polylineTrajectory(const std::vector<Eigen::VectorXd>& waypoints, int num_intervals,
                              double total_time_s) {
  if (waypoints.size() < 2) {
    throw std::invalid_argument("polylineTrajectory: needs at least 2 waypoints, got " +
                                std::to_string(waypoints.size()));
  }
  const int d = static_cast<int>(waypoints.front().size());
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    if (waypoints[k].size() != d || !waypoints[k].allFinite()) {
      throw std::invalid_argument("polylineTrajectory: waypoint " + std::to_string(k) +
                                  " must be finite and of length " + std::to_string(d));
    }
  }
  if (!(total_time_s > 0.0) || !std::isfinite(total_time_s)) {
    throw std::invalid_argument(
        "polylineTrajectory: total_time_s = " + formatNumber(total_time_s) + " must be positive");
  }
  if (num_intervals < 1) {
    throw std::invalid_argument("polylineTrajectory: num_intervals = " +
                                std::to_string(num_intervals) + " must be at least 1");
  }
  Trajectory trajectory(d, num_intervals, total_time_s / num_intervals);
  std::vector<double> cumulative(waypoints.size(), 0.0);
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    cumulative[k] =
        cumulative[k - 1] + (waypoints[k].head<2>() - waypoints[k - 1].head<2>()).norm();
  }
  const double length = cumulative.back();
  const double speed = length / total_time_s;
  trajectory.q(0) = waypoints.front();
  trajectory.q(num_intervals) = waypoints.back();
  std::size_t segment = 1;
  for (int i = 1; i < num_intervals; ++i) {
    const double s = length * i / num_intervals;
    while (segment + 1 < waypoints.size() && cumulative[segment] < s) ++segment;
    const Eigen::Vector2d a = waypoints[segment - 1].head<2>();
    const Eigen::Vector2d b = waypoints[segment].head<2>();
    const double segment_length = cumulative[segment] - cumulative[segment - 1];
    const Eigen::Vector2d dir =
        segment_length > 0.0 ? Eigen::Vector2d((b - a) / segment_length) : Eigen::Vector2d(0, 0);
    auto q = trajectory.q(i);
    auto qdot = trajectory.qdot(i);
    q.head<2>() = a + (s - cumulative[segment - 1]) * dir;
    qdot.head<2>() = speed * dir;
    if (d == 3) {
      const double previous = trajectory.q(i - 1)[2];
      q[2] = segment_length > 0.0 ? unwrapNear(std::atan2(dir.y(), dir.x()), previous) : previous;
      qdot[2] = 0.0;
    }
  }
  if (d == 3 && num_intervals > 1) {  // the goal's heading on the branch the path arrives on
    trajectory.q(num_intervals)[2] =
        unwrapNear(waypoints.back()[2], trajectory.q(num_intervals - 1)[2]);
  }
  return trajectory;
}

Trajectory densify(const Trajectory& trajectory, int points_per_interval) {
  if (points_per_interval < 0) {
    throw std::invalid_argument("densify: points_per_interval = " +
                                std::to_string(points_per_interval) + " must be non-negative");
  }
  if (trajectory.numIntervals() < 1) throw std::invalid_argument("densify: empty trajectory");
  const int d = trajectory.configurationDim();
  const int steps = points_per_interval + 1;
  const double dt = trajectory.dt();
  Trajectory dense(d, trajectory.numIntervals() * steps, dt / steps);
  for (int i = 0; i < trajectory.numIntervals(); ++i) {
    std::copy_n(trajectory.state(i), 2 * d, dense.state(i * steps));
    for (int j = 1; j < steps; ++j) {
      gpInterpolateState(gpInterpolationCoefficients(j * dt / steps, dt), d, trajectory.state(i),
                         trajectory.state(i + 1), dense.state(i * steps + j));
    }
  }
  const int last = trajectory.numIntervals();
  std::copy_n(trajectory.state(last), 2 * d, dense.state(last * steps));
  return dense;
}

std::vector<Eigen::VectorXd> configurations(const Trajectory& trajectory) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(trajectory.numStates());
  for (int i = 0; i < trajectory.numStates(); ++i) out.emplace_back(trajectory.q(i));
  return out;
}

double polylineLength(const Trajectory& trajectory) {
  double length = 0.0;
  for (int i = 1; i < trajectory.numStates(); ++i) {
    length += (trajectory.q(i).head<2>() - trajectory.q(i - 1).head<2>()).norm();
  }
  return length;
}

}  // namespace riskplan
