#pragma once
// The iGPMP2 window problem (private to optim/src): the ceres::Problem of one (re)plan over
// states [first_free − 1, N] — the heart of a replanning step — and the per-kind cost
// breakdown of its residual blocks (docs/math.md#held-states, #risk-factor).

#include <ceres/problem.h>

#include <memory>
#include <vector>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/signed_distance_field.h"
#include "riskplan/factors/risk_batch.h"
#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"

namespace riskplan::window_problem {

// A residual term kept for the per-kind cost breakdown (evaluated directly, which is cheaper
// than a Problem::Evaluate per kind). The Problem owns both functions.
struct Term {
  const ceres::CostFunction* cost_function;
  const double* blocks[2];
  const ceres::LossFunction* loss = nullptr;  // user terms only
};

enum FactorKind { kPrior, kObstacle, kRisk, kNonholonomic, kVelocity, kUser, kNumFactorKinds };

struct WindowTerms {
  std::vector<Term> terms[kNumFactorKinds];
};

// The problem of one optimisation window, built in this one place: states [held, N] with
// held = first_free − 1 and the goal N constant (both constant blocks), every factor that
// touches a free state: the GP prior per interval, the obstacle hinge and risk at support and
// interpolated points, nonholonomic (car), speed limit, then the user's terms.
template <int D>
struct WindowBuilder {
  const SignedDistanceField& sdf;
  const RobotModel& robot;
  const OptimizerSettings& settings;
  const ConfigMatrix<D> qc;
  const std::shared_ptr<const RiskCost> risk_cost;  // null: no risk factors

  // Adds the window's blocks to `problem`, with trajectory's states as parameter blocks. With a
  // batch (the problem's evaluation callback, on risk_cost), every risk factor's point is
  // registered with it and the factor reads its slot.
  WindowTerms build(Trajectory& trajectory, int first_free, ceres::Problem& problem,
                    RiskBatch* batch = nullptr) const;
};

extern template struct WindowBuilder<2>;
extern template struct WindowBuilder<3>;

// ½‖r‖² (½ρ for blocks with a loss) summed per kind at the current parameter values.
FactorCosts factorCosts(const WindowTerms& window);

}  // namespace riskplan::window_problem
