#pragma once
// The sampling-based planner's path cost (the paper's eq. (cost), docs/math.md#line-integral):
//
//     J(ς) = ∫_ς f(x) ds,   f(x) = max(exp(−γ(α − r_β(ĝ(x)))), 1) ≥ 1   (RiskCost)
//
// so J ≥ path length ≥ Euclidean distance between the ends, which makes the Euclidean distance
// an admissible motion-cost and cost-to-go heuristic and the path-length informed set
// {x : |x − s| + |x − g| ≤ J_best} a valid informed sampling domain.
//
// RiskLineIntegral is the OMPL-free numerics; makeRiskLineIntegralObjective wraps it as an
// ompl::base::OptimizationObjective (defined in the .cpp, so OMPL stays out of public headers;
// the declarations below only need OMPL's class names).

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <memory>
#include <vector>

#include "riskplan/gp/risk_cost.h"

namespace ompl {
namespace base {
class SpaceInformation;
class OptimizationObjective;
}  // namespace base
}  // namespace ompl

namespace riskplan {

// How f is evaluated at a point.
enum class RiskFieldEvaluation {
  // RiskCost::evaluate at the point: one GP posterior (O(n²) in the number of samples).
  kExact,
  // Bilinear interpolation of r_β on a lattice of spacing grid_spacing_m whose nodes are
  // evaluated exactly on first use and all invalidated when the GP's revision changes; f is
  // then formed from the interpolated r. See the .cpp for the error bound.
  kLazyGrid,
};

struct RiskLineIntegralSettings {
  // Upper bound on the quadrature step along an edge, m: an edge of length L is split into
  // n ≥ ceil(L/resolution_m) equal segments (n even, ≥ 2, for Simpson), so a long edge is
  // sampled as finely as a short one and cannot step over a peak a few resolutions wide.
  double resolution_m = 0.05;
  RiskFieldEvaluation evaluation = RiskFieldEvaluation::kExact;
  double grid_spacing_m = 0.05;  // kLazyGrid only
  // If set, f(x) = field(x) instead of the RiskCost's (kExact only), e.g. the f of the true
  // hazard for an oracle comparison. Must be ≥ 1 everywhere for the heuristics to stay
  // admissible.
  std::function<double(const Eigen::Vector2d&)> field;
  // If set, f(x) = kForbiddenRiskCost wherever r_β(x) > forbidden_above: a barrier that keeps
  // BIT*'s paths inside {r_β ≤ α} — the set the safety supervisor's plan check accepts —
  // while f stays ≥ 1 (the heuristic stays admissible) and finite (no ∞ arithmetic in OMPL).
  std::optional<double> forbidden_above;
};

constexpr double kForbiddenRiskCost = 1e6;

// Thread safety: kExact is safe for concurrent const calls (as the GP is); kLazyGrid fills its
// cache from const calls and is for one thread at a time (BIT* is single-threaded).
class RiskLineIntegral {
 public:
  // Throws std::invalid_argument for a non-positive or non-finite resolution or grid spacing,
  // or a field override together with kLazyGrid.
  RiskLineIntegral(RiskCost cost, RiskLineIntegralSettings settings = {});
  ~RiskLineIntegral();
  RiskLineIntegral(const RiskLineIntegral&) = delete;
  RiskLineIntegral& operator=(const RiskLineIntegral&) = delete;

  double stateCost(const Eigen::Vector2d& x) const;  // f(x), ≥ 1
  // ∫ f ds along the straight segment a→b: composite Simpson on n equal segments, n the
  // smallest even number ≥ max(2, ceil(|b − a|/h)) (n + 1 evaluations of f); 0 when a = b.
  double motionCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // (1 − 1e-6)·|b − a| < motionCost(a, b), since f ≥ 1 (Simpson's positive weights keep that).
  // Strictly below: with the exact |b − a|, a vertex on a risk-free, straight stretch of the
  // best path has a lower bound equal to the solution's cost up to rounding, and OMPL 1.5's
  // BIT* then prunes it from its own solution and follows the pruned vertex's null parent
  // (a segfault, seen in point_small episodes 14 and 43).
  static double motionCostHeuristic(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (1.0 - 1e-6) * (b - a).norm();
  }
  // Σ motionCost over consecutive vertices of a polyline.
  double pathCost(const std::vector<Eigen::Vector2d>& vertices) const;

  // Evaluations of f since construction (or resetCounters), for measurements; with kLazyGrid
  // exactEvaluations counts only the GP queries made to fill grid nodes.
  std::uint64_t evaluations() const { return evaluations_.load(std::memory_order_relaxed); }
  std::uint64_t exactEvaluations() const {
    return exact_evaluations_.load(std::memory_order_relaxed);
  }
  void resetCounters() const;

  const RiskCost& riskCost() const { return cost_; }
  const RiskLineIntegralSettings& settings() const { return settings_; }

 private:
  struct LazyGrid;
  double gridRisk(const Eigen::Vector2d& x) const;
  double costFromRisk(double risk) const;

  RiskCost cost_;
  RiskLineIntegralSettings settings_;
  std::unique_ptr<LazyGrid> grid_;
  mutable std::atomic<std::uint64_t> evaluations_{0};
  mutable std::atomic<std::uint64_t> exact_evaluations_{0};
};

// Which informed sampler the objective allocates for BIT*.
enum class InformedSamplerKind {
  // Direct sampling of the path-length informed ellipse ∩ bounds (2-D), from an RNG seeded
  // per allocation from (seed, allocation count): a planner's sample sequence depends only on
  // its own seed and history, not on what else the process has created. Default.
  kSeededEllipse,
  // ompl::base::PathLengthDirectInfSampler: same distribution, but its RNG is seeded from
  // OMPL's process-wide seed sequence, so runs repeat only with ompl::RNG::setSeed called first
  // and the same order of OMPL object creation in the process.
  kOmplPathLengthDirect,
};

// The kSeededEllipse sampler's map from (u₁, u₂) ∈ [0, 1)² onto the path-length informed set
// {x : |x − start| + |x − goal| ≤ max_cost}, max_cost > |goal − start|, uniform in area:
//     x = m + R diag(c/2, √(c² − d²)/2) √u₁ (cos 2πu₂, sin 2πu₂)ᵀ,
// m the midpoint, R the rotation onto goal − start, d = |goal − start|, c = max_cost.
Eigen::Vector2d pathLengthEllipsePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                       double max_cost, double u1, double u2);

struct RiskObjectiveOptions {
  InformedSamplerKind sampler = InformedSamplerKind::kSeededEllipse;
  std::uint32_t seed = 1;  // kSeededEllipse only
};

// The OMPL objective for a 2-D ompl::base::RealVectorStateSpace: motionCost = integral's
// motionCost, stateCost = f, motionCostHeuristic and cost-to-go = Euclidean distance (to the
// goal region, minus its threshold), allocInformedStateSampler per options. Costs combine by
// addition, identity 0 (the default of ompl::base::OptimizationObjective). The objective keeps
// the integral alive.
std::shared_ptr<ompl::base::OptimizationObjective> makeRiskLineIntegralObjective(
    const std::shared_ptr<ompl::base::SpaceInformation>& space_information,
    std::shared_ptr<const RiskLineIntegral> integral, RiskObjectiveOptions options = {});

// Plain path length (ompl::base::PathLengthOptimizationObjective) with the informed sampler
// chosen by options: the shortest-path baseline with the same sampling as the risk objective.
std::shared_ptr<ompl::base::OptimizationObjective> makePathLengthObjective(
    const std::shared_ptr<ompl::base::SpaceInformation>& space_information,
    RiskObjectiveOptions options = {});

}  // namespace riskplan
