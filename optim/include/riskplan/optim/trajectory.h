#pragma once
// A GP trajectory: N + 1 support states x_i = [q_i; q̇_i] at t_i = iΔ
// (docs/math.md#gp-prior, #gp-interpolation).

#include <Eigen/Core>
#include <vector>

namespace riskplan {

// Support states are stored contiguously in one std::vector<double> of (N + 1)·2d values,
// allocated once at construction and never resized, so state(i) is a stable address that
// Ceres can use as parameter block i. Copies own their own storage.
// q = [x, y] (point) or [x, y, θ] (car, θ unwrapped); q̇ in the world frame. Units m, rad, s.
class Trajectory {
 public:
  using ConstSegment = Eigen::Map<const Eigen::VectorXd>;
  using Segment = Eigen::Map<Eigen::VectorXd>;

  Trajectory() = default;
  // All states zero. Throws std::invalid_argument unless d ∈ {2, 3}, N ≥ 1 and Δ > 0.
  Trajectory(int configuration_dim, int num_intervals, double dt_s);

  int configurationDim() const { return d_; }                               // d
  int stateDim() const { return 2 * d_; }                                   // 2d
  int numIntervals() const { return num_intervals_; }                       // N
  int numStates() const { return data_.empty() ? 0 : num_intervals_ + 1; }  // N + 1
  double dt() const { return dt_s_; }                                       // Δ, s
  double totalTime() const { return num_intervals_ * dt_s_; }               // T = NΔ, s
  double time(int i) const { return i * dt_s_; }                            // t_i, s

  // Parameter block i: 2d doubles [q_i; q̇_i]. i is not range-checked (hot path).
  double* state(int i) { return data_.data() + static_cast<std::size_t>(i) * 2 * d_; }
  const double* state(int i) const { return data_.data() + static_cast<std::size_t>(i) * 2 * d_; }

  Segment q(int i) { return Segment(state(i), d_); }
  ConstSegment q(int i) const { return ConstSegment(state(i), d_); }
  Segment qdot(int i) { return Segment(state(i) + d_, d_); }
  ConstSegment qdot(int i) const { return ConstSegment(state(i) + d_, d_); }
  ConstSegment x(int i) const { return ConstSegment(state(i), 2 * d_); }

  // Throws std::invalid_argument for a bad index or a vector of the wrong length.
  void setState(int i, const Eigen::VectorXd& x);

  // GP-mean state at absolute time t ∈ [0, T] (clamped), by the closed-form interpolation
  // between the enclosing support states.
  Eigen::VectorXd interpolate(double t_s) const;

  const std::vector<double>& data() const { return data_; }

 private:
  int d_ = 0;
  int num_intervals_ = 0;
  double dt_s_ = 0.0;
  std::vector<double> data_;
};

// Constant-velocity straight line from start_q to goal_q over total_time_s with N intervals:
// q_i = start + (i/N)(goal − start), q̇_i = (goal − start)/T for the interior states, and zero
// velocity at both ends (the reference problem's rest-to-rest boundary conditions).
// Car (d = 3): interior θ = heading of the line (the 2π-representative nearest start θ),
// θ̇ = 0; start θ as given, goal θ its 2π-representative nearest the line's heading (N > 1; the
// line heading is start θ if the positions coincide).
// perpendicular_offset_m bends the interior states by a·sin(π t/T) along the line's left
// normal (velocities follow the derivative); 0 gives the exact line. It breaks the symmetry
// of problems whose straight line runs through an obstacle's centre, where the sideways
// gradient vanishes (TrajectoryOptimizer uses it; see OptimizerSettings).
// Throws std::invalid_argument for mismatched or wrong-sized configurations, N < 1, T ≤ 0.
Trajectory straightLineTrajectory(const Eigen::VectorXd& start_q, const Eigen::VectorXd& goal_q,
                                  int num_intervals, double total_time_s,
                                  double perpendicular_offset_m = 0.0);

// Constant speed along a polyline of configurations (start, via points..., goal) over
// total_time_s: the support states are spaced evenly in arc length, interior velocities point
// along the segment they lie on at speed L/T, both ends are at rest. Car: interior θ = the
// heading of that segment (unwrapped along the path), θ̇ = 0; start θ as given, goal θ its
// 2π-representative nearest the last interior heading (N > 1; via-point θ is ignored). For seeding the optimiser from a coarse path (e.g. a sampling planner's). Throws
// std::invalid_argument for fewer than 2 points, mixed or wrong lengths, N < 1, T ≤ 0.
Trajectory polylineTrajectory(const std::vector<Eigen::VectorXd>& waypoints, int num_intervals,
                              double total_time_s);

// GP interpolation of every interval at points_per_interval (M ≥ 0) evenly spaced interior
// times t_i + jΔ/(M + 1), j = 1..M, for execution and plotting. The result is a Trajectory
// of N(M + 1) intervals of Δ/(M + 1) whose states are the GP mean (original support states
// included, in place). Throws std::invalid_argument for M < 0 or an empty trajectory.
Trajectory densify(const Trajectory& trajectory, int points_per_interval);

// q_i of every support state (what checkCollisions takes).
std::vector<Eigen::VectorXd> configurations(const Trajectory& trajectory);

// Σ |p_{i+1} − p_i| over the support states' planar positions, m (use on a densified
// trajectory to approximate arc length).
double polylineLength(const Trajectory& trajectory);

}  // namespace riskplan
