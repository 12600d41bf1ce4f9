#include "window_problem.h"

#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "riskplan/factors/gp_prior_factor.h"
#include "riskplan/factors/interpolated_cost.h"
#include "riskplan/factors/interpolated_obstacle_factor.h"
#include "riskplan/factors/interpolated_risk_factor.h"
#include "riskplan/factors/nonholonomic_factor.h"
#include "riskplan/factors/obstacle_factor.h"
#include "riskplan/factors/risk_factor.h"
#include "riskplan/factors/velocity_limit_factor.h"
#include "riskplan/factors/yaw_rate_limit_factor.h"
#include "riskplan/optim/cost_term.h"

namespace riskplan::window_problem {
namespace {

// What the user's CostTerms add to: the window's problem, shapes checked by CostTermContext.
class WindowContext final : public CostTermContext {
 public:
  WindowContext(Trajectory& trajectory, int first_free, std::vector<double> interpolation_times,
                ceres::Problem& problem, std::vector<Term>& terms)
      : CostTermContext(trajectory, first_free, std::move(interpolation_times)),
        trajectory_(trajectory),
        problem_(problem),
        terms_(terms) {}

 private:
  void addBlock(std::unique_ptr<ceres::CostFunction> cost,
                std::unique_ptr<ceres::LossFunction> loss, int a, int b) override {
    double* x_a = trajectory_.state(a);
    double* x_b = b < 0 ? nullptr : trajectory_.state(b);
    // The Problem takes ownership (ProblemOptions' default TAKE_OWNERSHIP) and deletes both
    // when the window's solve ends.
    ceres::CostFunction* f = cost.release();
    ceres::LossFunction* rho = loss.release();
    if (x_b == nullptr) {
      problem_.AddResidualBlock(f, rho, x_a);
    } else {
      problem_.AddResidualBlock(f, rho, x_a, x_b);
    }
    terms_.push_back(Term{f, {x_a, x_b}, rho});
  }

  Trajectory& trajectory_;
  ceres::Problem& problem_;
  std::vector<Term>& terms_;
};

double termsCost(const std::vector<Term>& terms, std::vector<double>& scratch) {
  double cost = 0.0;
  for (const Term& term : terms) {
    scratch.resize(static_cast<std::size_t>(term.cost_function->num_residuals()));
    if (!term.cost_function->Evaluate(term.blocks, scratch.data(), nullptr)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    double squared_norm = 0.0;
    for (double r : scratch) squared_norm += r * r;
    if (term.loss == nullptr) {
      cost += 0.5 * squared_norm;
    } else {
      double rho[3];
      term.loss->Evaluate(squared_norm, rho);
      cost += 0.5 * rho[0];
    }
  }
  return cost;
}

}  // namespace

template <int D>
WindowTerms WindowBuilder<D>::build(Trajectory& trajectory, int first_free,
                                  ceres::Problem& problem, RiskBatch* batch) const {
  WindowTerms window;
  const int n = trajectory.numIntervals();
  const int held = first_free - 1;
  const double dt = trajectory.dt();
  const int m = settings.interpolation_points;
  const bool risk = risk_cost != nullptr;

  auto add = [&](FactorKind kind, ceres::CostFunction* f, double* a, double* b = nullptr) {
    if (b == nullptr) {
      problem.AddResidualBlock(f, nullptr, a);
    } else {
      problem.AddResidualBlock(f, nullptr, a, b);
    }
    window.terms[kind].push_back(Term{f, {a, b}});
  };

  for (int i = held; i <= n; ++i) problem.AddParameterBlock(trajectory.state(i), 2 * D);
  problem.SetParameterBlockConstant(trajectory.state(held));
  problem.SetParameterBlockConstant(trajectory.state(n));

  for (int i = held; i < n; ++i) {
    double* x_i = trajectory.state(i);
    double* x_next = trajectory.state(i + 1);
    add(kPrior, new GpPriorFactor<D>(dt, qc), x_i, x_next);
    for (int j = 1; j <= m; ++j) {
      const double tau = j * dt / (m + 1);
      add(kObstacle,
          new InterpolatedObstacleFactor<D>(sdf, robot, settings.obstacle_epsilon_m,
                                            settings.obstacle_sigma, dt, tau),
          x_i, x_next);
      if (risk && settings.risk_at_interpolated_points) {
        // The factor's own coefficients (the same call), so the batch's p(τ) matches its bits.
        const int slot = batch != nullptr ? batch->addInterpolatedPoint(
                                                x_i, x_next, gpInterpolationCoefficients(tau, dt))
                                          : -1;
        add(kRisk,
            new InterpolatedRiskFactor<D>(risk_cost, settings.risk_sigma, dt, tau, batch, slot),
            x_i, x_next);
      }
      if constexpr (D == 3) {
        if (settings.kinematics_at_interpolated_points) {
          add(kNonholonomic,
              new InterpolatedCost(
                  std::make_unique<NonholonomicFactor>(settings.nonholonomic_sigma), D, dt, tau),
              x_i, x_next);
          if (settings.max_turn_rate_radps) {
            add(kVelocity,
                new InterpolatedCost(std::make_unique<YawRateLimitFactor>(
                                         *settings.max_turn_rate_radps, settings.turn_rate_sigma),
                                     D, dt, tau),
                x_i, x_next);
          }
        }
      }
    }
  }
  for (int i = first_free; i < n; ++i) {
    double* x = trajectory.state(i);
    add(kObstacle,
        new ObstacleFactor<D>(sdf, robot, settings.obstacle_epsilon_m, settings.obstacle_sigma),
        x);
    if (risk) {
      const int slot = batch != nullptr ? batch->addSupportPoint(x) : -1;
      add(kRisk, new RiskFactor<D>(risk_cost, settings.risk_sigma, batch, slot), x);
    }
    if constexpr (D == 3) {  // d = 3 is the car (ObstacleFactor<3> checks the robot)
      add(kNonholonomic, new NonholonomicFactor(settings.nonholonomic_sigma), x);
      if (settings.max_turn_rate_radps) {
        add(kVelocity,
            new YawRateLimitFactor(*settings.max_turn_rate_radps, settings.turn_rate_sigma), x);
      }
    }
    if (settings.max_speed_mps) {
      add(kVelocity, new VelocityLimitFactor<D>(*settings.max_speed_mps, settings.speed_sigma),
          x);
    }
  }
  // User terms last, so that every factor of a window is built in this one function and
  // shows up in the per-kind cost breakdown.
  if (!settings.user_terms.empty()) {
    std::vector<double> taus;
    for (int j = 1; j <= m; ++j) taus.push_back(j * dt / (m + 1));
    WindowContext context(trajectory, first_free, std::move(taus), problem, window.terms[kUser]);
    for (const std::shared_ptr<const CostTerm>& term : settings.user_terms) {
      term->addResiduals(context);
    }
  }
  return window;
}

template struct WindowBuilder<2>;
template struct WindowBuilder<3>;

FactorCosts factorCosts(const WindowTerms& window) {
  std::vector<double> scratch;
  FactorCosts costs;
  costs.prior = termsCost(window.terms[kPrior], scratch);
  costs.obstacle = termsCost(window.terms[kObstacle], scratch);
  costs.risk = termsCost(window.terms[kRisk], scratch);
  costs.nonholonomic = termsCost(window.terms[kNonholonomic], scratch);
  costs.velocity = termsCost(window.terms[kVelocity], scratch);
  costs.user = termsCost(window.terms[kUser], scratch);
  costs.total =
      costs.prior + costs.obstacle + costs.risk + costs.nonholonomic + costs.velocity + costs.user;
  return costs;
}

}  // namespace riskplan::window_problem
