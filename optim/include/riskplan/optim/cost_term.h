#pragma once
// The extension point of TrajectoryOptimizer: user-defined cost terms, added to the
// ceres::Problem of every optimisation window (every batch solve and every iGPMP2 replan)
// after the built-in factors, without changing riskplan.
//
//   class KeepClear : public riskplan::PointwiseCostTerm {
//     std::unique_ptr<ceres::CostFunction> makeCost(const riskplan::CostPoint&) const override {
//       return std::make_unique<MyHingeOnQ>(...);  // one block: q (d values)
//     }
//   };
//   settings.optimizer.user_terms.push_back(std::make_shared<KeepClear>());
//
// Contract
// - When: TrajectoryOptimizer::optimize builds a fresh ceres::Problem per call and calls
//   CostTerm::addResiduals once per call, on the calling thread, after the built-in factors.
//   IncrementalGpmp2Planner calls optimize once in start() and once per update() (with
//   first_free = k + 1), so a term is added at every replan. Nothing is called when the window
//   has no free state (first_free = N).
// - What it sees: only the window [held, N], held = first_free − 1. States [first_free, N − 1]
//   are free; x_held (the last traversed state) and x_N (the goal) are constant blocks; states
//   before held are not in the problem, and the context refuses them.
// - Ownership: every add*() call takes ownership of a fresh CostFunction (and LossFunction);
//   the Problem deletes them when the window's solve ends. A term therefore creates new cost
//   functions at every call (it is a factory); it must not keep or reuse them across calls.
//   The term itself is shared (std::shared_ptr<const CostTerm>) and outlives the optimiser.
// - Thread safety: addResiduals is const. One term object may be shared by planners running in
//   different threads (e.g. a campaign), so it must not mutate unsynchronised state. The cost
//   functions it creates are evaluated by Ceres, concurrently when num_threads > 1.
// - Cost: the residuals' ½ρ(‖r‖²) (½‖r‖² without a loss) is part of the solved cost and is
//   reported in FactorCosts::user. Residuals are dimensionless by convention (divide by a σ
//   in the residual's units, like the built-in factors).
// - Errors: add*() throws std::invalid_argument for an index outside the window or a cost
//   function whose blocks do not match (Ceres would abort instead); an exception thrown by a
//   term propagates out of optimize() (and IncrementalGpmp2Planner::update()).

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "riskplan/optim/trajectory.h"

namespace riskplan {

// The window being built, as a CostTerm sees it. Times are trajectory times, s from the
// trajectory's first state (t_i = iΔ). States are [q; q̇] (2d values; m, rad, m/s, rad/s).
class CostTermContext {
 public:
  virtual ~CostTermContext() = default;
  CostTermContext(const CostTermContext&) = delete;
  CostTermContext& operator=(const CostTermContext&) = delete;

  int configurationDim() const { return trajectory_.configurationDim(); }  // d
  int stateDim() const { return trajectory_.stateDim(); }                  // 2d
  int numIntervals() const { return trajectory_.numIntervals(); }          // N
  double dt() const { return trajectory_.dt(); }                           // Δ, s
  double time(int i) const { return trajectory_.time(i); }                 // t_i, s
  int heldIndex() const { return first_free_ - 1; }    // constant block (last traversed state)
  int firstFree() const { return first_free_; }        // first free state
  int lastFree() const { return numIntervals() - 1; }  // x_N, the goal, is constant

  // Value of state i ∈ [held, N] before the solve (the warm start). Throws std::out_of_range
  // outside the window.
  Trajectory::ConstSegment state(int i) const;

  // τ_j = jΔ/(M + 1), j = 1..M (M = OptimizerSettings::interpolation_points): the interior
  // times of every interval at which the built-in obstacle and risk factors are evaluated.
  const std::vector<double>& interpolationTimes() const { return interpolation_times_; }

  // A cost on one free support state, i ∈ [firstFree(), lastFree()]. cost has one parameter
  // block: x_i (2d), or q_i (d; wrapped in ConfigurationCost).
  void addStateCost(int i, std::unique_ptr<ceres::CostFunction> cost,
                    std::unique_ptr<ceres::LossFunction> loss = nullptr);

  // A cost on two consecutive states, i ∈ [heldIndex(), lastFree()]: parameter blocks x_i (2d),
  // x_{i+1} (2d). For i = heldIndex() the first block is constant.
  void addIntervalCost(int i, std::unique_ptr<ceres::CostFunction> cost,
                       std::unique_ptr<ceres::LossFunction> loss = nullptr);

  // A cost on the GP-interpolated point at t_i + τ, i ∈ [heldIndex(), lastFree()], τ ∈ [0, Δ]:
  // cost has one parameter block, q(τ) (d) or x(τ) (2d), and is wrapped in InterpolatedCost
  // (riskplan/factors/interpolated_cost.h), which applies the chain rule through Λ(τ), Ψ(τ).
  void addInterpolatedCost(int i, double tau_s, std::unique_ptr<ceres::CostFunction> cost,
                           std::unique_ptr<ceres::LossFunction> loss = nullptr);

  // Residual blocks added through this context so far.
  int numAdded() const { return num_added_; }

 protected:
  // trajectory must outlive the context; 1 ≤ first_free < N.
  CostTermContext(const Trajectory& trajectory, int first_free,
                  std::vector<double> interpolation_times);

 private:
  // Adds a residual block on states a and b (b < 0: one block), shapes already checked.
  virtual void addBlock(std::unique_ptr<ceres::CostFunction> cost,
                        std::unique_ptr<ceres::LossFunction> loss, int a, int b) = 0;

  const Trajectory& trajectory_;
  int first_free_;
  std::vector<double> interpolation_times_;
  int num_added_ = 0;
};

// A user-defined cost term: adds its residual blocks to each window through the context.
class CostTerm {
 public:
  virtual ~CostTerm() = default;
  virtual void addResiduals(CostTermContext& context) const = 0;
};

// Where a PointwiseCostTerm's cost is applied: a support state (τ = 0) or an interpolated
// point t_i + τ inside interval i.
struct CostPoint {
  int interval = 0;           // i
  double tau_s = 0.0;         // τ, s from t_i
  double t_s = 0.0;           // t_i + τ, trajectory time, s
  bool support = true;        // on x_i itself (a free support state) rather than interpolated
  int configuration_dim = 2;  // d: a cost on q has a block of d values, on x of 2d
};

// A cost on one configuration or state applied at the same points as the built-in obstacle
// factors: every free support state x_i, i ∈ [firstFree, lastFree], and the interpolation
// times τ_j of every interval i ∈ [heldIndex, lastFree]. makeCost returns a fresh cost function
// with one parameter block, q (d) or x (2d), or nullptr to skip that point.
class PointwiseCostTerm : public CostTerm {
 public:
  explicit PointwiseCostTerm(bool at_support_states = true, bool at_interpolated_points = true)
      : at_support_states_(at_support_states), at_interpolated_points_(at_interpolated_points) {}

  void addResiduals(CostTermContext& context) const override;

  virtual std::unique_ptr<ceres::CostFunction> makeCost(const CostPoint& point) const = 0;
  // Loss of the residuals at one point; none by default.
  virtual std::unique_ptr<ceres::LossFunction> makeLoss(const CostPoint& /*point*/) const {
    return nullptr;
  }

 private:
  bool at_support_states_;
  bool at_interpolated_points_;
};

}  // namespace riskplan
