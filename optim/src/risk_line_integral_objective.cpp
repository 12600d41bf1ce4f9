// Risk line-integral objective for OMPL (docs/math.md#line-integral).
//
// Quadrature: composite Simpson on an even n ≥ ceil(L/h) of equal segments. Its weights
// (1, 4, 2, …, 4, 1)·L/(3n) are positive and sum to L, so the computed J is exactly L where
// f ≡ 1 (the heuristic |b − a| is tight on safe edges) and never below L (every node value
// ≥ 1): the Euclidean heuristic stays admissible for the *computed* cost, not only for the exact
// integral. On the exponential flanks of a peak Simpson is O(h⁴); only at the kink of
// f = max(·, 1), where f' jumps from 0 to γ r′ at f = 1, is the local error O(h²), and small.
// Measured against a 2 mm integration: ≤ 4e-4 relative at h = 5 cm, where the trapezoid
// rule gave 7e-3, for the same number of GP queries.
//
// Lazy grid (RiskFieldEvaluation::kLazyGrid): r_β on the lattice {(i h_g, j h_g)}, nodes
// computed exactly on first use, bilinear in between. On a cell the interpolation error is
//     |r − I r| ≤ (h_g²/8)(‖∂²r/∂x₁²‖∞ + ‖∂²r/∂x₂²‖∞),
// and f is γf-Lipschitz in r, so |Δf|/f ≤ γ|r − I r|. For a posterior bump of height A with
// SE length scale ℓ, |∂²μ/∂x²| ≤ A/ℓ² (attained at the top of a single bump), so with A = 100,
// ℓ = 1 m, h_g = 0.05 m, γ = 0.1 the relative error of f is ≲ 0.6 % (the σ term adds a bump
// of height c_β s_f of the same width). Measured: ≤ 0.72 % per edge on random edges through a
// seen 100-high peak (test_bitstar_objective), and BIT*'s final path on the grid costs the
// same to 0.01 % under the exact f (bench_bitstar). kExact remains the default.

#include "riskplan/optim/risk_line_integral_objective.h"
#include "riskplan/core/format.h"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace riskplan {

namespace ob = ompl::base;

// ---------------------------------------------------------------------------------------------
// RiskLineIntegral

struct RiskLineIntegral::LazyGrid {
  double spacing = 0.05;
  std::uint64_t revision = std::numeric_limits<std::uint64_t>::max();
  std::unordered_map<std::uint64_t, double> risk;  // key: (uint32 i) << 32 | (uint32 j)
};

RiskLineIntegral::RiskLineIntegral(RiskCost cost, RiskLineIntegralSettings settings)
    : cost_(std::move(cost)), settings_(settings) {
  if (!(settings_.resolution_m > 0.0) || !std::isfinite(settings_.resolution_m)) {
    throw std::invalid_argument("RiskLineIntegral: resolution_m must be positive and finite, got " +
                                formatNumber(settings_.resolution_m));
  }
  if (settings_.evaluation == RiskFieldEvaluation::kLazyGrid) {
    if (settings_.field) {
      throw std::invalid_argument("RiskLineIntegral: a field override needs kExact evaluation");
    }
    if (!(settings_.grid_spacing_m > 0.0) || !std::isfinite(settings_.grid_spacing_m)) {
      throw std::invalid_argument(
          "RiskLineIntegral: grid_spacing_m must be positive and finite, got " +
          formatNumber(settings_.grid_spacing_m));
    }
    grid_ = std::make_unique<LazyGrid>();
    grid_->spacing = settings_.grid_spacing_m;
  }
}

RiskLineIntegral::~RiskLineIntegral() = default;

void RiskLineIntegral::resetCounters() const {
  evaluations_.store(0, std::memory_order_relaxed);
  exact_evaluations_.store(0, std::memory_order_relaxed);
}

double RiskLineIntegral::costFromRisk(double risk) const {
  // f = max(exp(−γ(α − r)), 1) as RiskCost::evaluate forms it, with the same cap on the
  // exponent (risk_cost.cpp: 50) so both modes agree far inside a peak.
  constexpr double kMaxExponent = 50.0;
  const RiskCostParameters& p = cost_.parameters();
  return std::max(std::exp(std::min(-p.gamma * (p.alpha - risk), kMaxExponent)), 1.0);
}

double RiskLineIntegral::gridRisk(const Eigen::Vector2d& x) const {
  LazyGrid& g = *grid_;
  const std::uint64_t revision = cost_.gp().revision();
  if (revision != g.revision) {
    g.risk.clear();
    g.revision = revision;
  }
  const double u = x.x() / g.spacing;
  const double v = x.y() / g.spacing;
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  const auto i0 = static_cast<std::int64_t>(fu);
  const auto j0 = static_cast<std::int64_t>(fv);
  const double su = u - fu;
  const double sv = v - fv;
  auto node = [&](std::int64_t i, std::int64_t j) {
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
                              static_cast<std::uint32_t>(j);
    auto it = g.risk.find(key);
    if (it != g.risk.end()) return it->second;
    exact_evaluations_.fetch_add(1, std::memory_order_relaxed);
    const double r = cost_.risk(
        Eigen::Vector2d(static_cast<double>(i) * g.spacing, static_cast<double>(j) * g.spacing));
    g.risk.emplace(key, r);
    return r;
  };
  return (1.0 - su) * (1.0 - sv) * node(i0, j0) + su * (1.0 - sv) * node(i0 + 1, j0) +
         (1.0 - su) * sv * node(i0, j0 + 1) + su * sv * node(i0 + 1, j0 + 1);
}

double RiskLineIntegral::stateCost(const Eigen::Vector2d& x) const {
  evaluations_.fetch_add(1, std::memory_order_relaxed);
  if (grid_) {
    const double r = gridRisk(x);
    if (settings_.forbidden_above && r > *settings_.forbidden_above) return kForbiddenRiskCost;
    return costFromRisk(r);
  }
  exact_evaluations_.fetch_add(1, std::memory_order_relaxed);
  if (settings_.field) return settings_.field(x);
  const RiskCostValue value = cost_.evaluate(x, false);
  if (settings_.forbidden_above && value.risk > *settings_.forbidden_above) {
    return kForbiddenRiskCost;
  }
  return value.cost;
}

double RiskLineIntegral::motionCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const double length = (b - a).norm();
  if (length == 0.0) return 0.0;
  // Composite Simpson on an even number n ≥ 2 of segments no longer than the resolution.
  int n = std::max(2, static_cast<int>(std::ceil(length / settings_.resolution_m)));
  n += n % 2;
  const Eigen::Vector2d step = (b - a) / static_cast<double>(n);
  double sum = stateCost(a) + stateCost(b);
  for (int i = 1; i < n; ++i)
    sum += (i % 2 ? 4.0 : 2.0) * stateCost(a + static_cast<double>(i) * step);
  return sum * length / (3.0 * static_cast<double>(n));
}

double RiskLineIntegral::pathCost(const std::vector<Eigen::Vector2d>& vertices) const {
  double total = 0.0;
  for (std::size_t i = 1; i < vertices.size(); ++i)
    total += motionCost(vertices[i - 1], vertices[i]);
  return total;
}

Eigen::Vector2d pathLengthEllipsePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                       double max_cost, double u1, double u2) {
  const double d = (goal - start).norm();
  const Eigen::Vector2d axis =
      d > 0.0 ? Eigen::Vector2d((goal - start) / d) : Eigen::Vector2d::UnitX();
  const double a = 0.5 * max_cost;
  const double b = 0.5 * std::sqrt(std::max(max_cost * max_cost - d * d, 0.0));
  const double radius = std::sqrt(u1);  // the disc's area element is r dr dθ
  const double angle = 2.0 * M_PI * u2;
  return 0.5 * (start + goal) + a * radius * std::cos(angle) * axis +
         b * radius * std::sin(angle) * Eigen::Vector2d(-axis.y(), axis.x());
}

// ---------------------------------------------------------------------------------------------
// OMPL adapters

namespace {

Eigen::Vector2d toEigen(const ob::State* state) {
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return {s->values[0], s->values[1]};
}

// SplitMix64 finaliser: decorrelates the seeds of successive allocations.
std::uint32_t mixSeed(std::uint32_t seed, std::uint64_t index) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) + index + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  // ompl::RNG seeds of 0 mean "pick one for me"; avoid it.
  const auto out = static_cast<std::uint32_t>(z);
  return out == 0u ? 1u : out;
}

// Uniform samples of {x ∈ B : |x − s| + |x − g| ≤ c} ∩ {|x − s| + |x − g| ≥ c_min} for the
// 2-D box B, the path-length informed set of one start s and one goal g. Direct sampling of the
// ellipse (foci s, g, major axis c, minor axis sqrt(c² − |g − s|²)) when it is smaller than
// the box, else of the box; the other set by rejection. The same distribution as
// ob::PathLengthDirectInfSampler, from an RNG with a local seed.
class SeededEllipseSampler : public ob::InformedSampler {
 public:
  SeededEllipseSampler(const ob::ProblemDefinitionPtr& problem, unsigned int max_calls,
                       std::uint32_t seed)
      : ob::InformedSampler(problem, max_calls) {
    if (problem->getStartStateCount() != 1u) {
      throw std::invalid_argument("SeededEllipseSampler: needs exactly one start state, got " +
                                  std::to_string(problem->getStartStateCount()));
    }
    const auto* goal = problem->getGoal()->as<ob::GoalSampleableRegion>();
    if (goal->maxSampleCount() != 1u) {
      throw std::invalid_argument("SeededEllipseSampler: needs exactly one goal state");
    }
    const auto* space = space_->as<ob::RealVectorStateSpace>();
    if (space->getDimension() != 2u) {
      throw std::invalid_argument("SeededEllipseSampler: needs a 2-D RealVectorStateSpace");
    }
    const ob::RealVectorBounds& bounds = space->getBounds();
    low_ = {bounds.low[0], bounds.low[1]};
    high_ = {bounds.high[0], bounds.high[1]};
    start_ = toEigen(problem->getStartState(0u));
    ob::State* goal_state = space_->allocState();
    goal->sampleGoal(goal_state);
    goal_ = toEigen(goal_state);
    space_->freeState(goal_state);
    focal_distance_ = (goal_ - start_).norm();
    rng_.setLocalSeed(seed);
  }

  bool sampleUniform(ob::State* state, const ob::Cost& max_cost) override {
    return sample(state, -std::numeric_limits<double>::infinity(), max_cost.value());
  }

  bool sampleUniform(ob::State* state, const ob::Cost& min_cost,
                     const ob::Cost& max_cost) override {
    return sample(state, min_cost.value(), max_cost.value());
  }

  bool hasInformedMeasure() const override { return true; }

  double getInformedMeasure(const ob::Cost& current_cost) const override {
    return std::min(space_->getMeasure(), ellipseArea(current_cost.value()));
  }

 private:
  double ellipseArea(double c) const {
    if (!std::isfinite(c)) return std::numeric_limits<double>::infinity();
    if (c <= focal_distance_) return 0.0;
    return M_PI * 0.25 * c * std::sqrt(c * c - focal_distance_ * focal_distance_);
  }

  double heuristicCost(const Eigen::Vector2d& x) const {
    return (x - start_).norm() + (goal_ - x).norm();
  }

  bool sample(ob::State* state, double min_cost, double max_cost) {
    // Bounded so a call always returns; BIT* passes max_calls = UINT_MAX and retries.
    const unsigned int attempts = std::min(numIters_, kMaxAttemptsPerCall);
    const bool informed = std::isfinite(max_cost);
    if (informed && max_cost <= focal_distance_) return false;
    const bool sample_ellipse = informed && ellipseArea(max_cost) < space_->getMeasure();
    for (unsigned int k = 0; k < attempts; ++k) {
      Eigen::Vector2d x;
      if (sample_ellipse) {
        const double u1 = rng_.uniform01();
        const double u2 = rng_.uniform01();
        x = pathLengthEllipsePoint(start_, goal_, max_cost, u1, u2);
        if ((x.array() < low_.array()).any() || (x.array() > high_.array()).any()) continue;
      } else {
        x = {rng_.uniformReal(low_.x(), high_.x()), rng_.uniformReal(low_.y(), high_.y())};
        if (informed && heuristicCost(x) > max_cost) continue;
      }
      if (heuristicCost(x) < min_cost) continue;
      auto* s = state->as<ob::RealVectorStateSpace::StateType>();
      s->values[0] = x.x();
      s->values[1] = x.y();
      return true;
    }
    return false;
  }

  static constexpr unsigned int kMaxAttemptsPerCall = 100000;
  ompl::RNG rng_;
  Eigen::Vector2d low_, high_, start_, goal_;
  double focal_distance_ = 0.0;
};

class RiskLineIntegralObjective : public ob::OptimizationObjective {
 public:
  RiskLineIntegralObjective(const ob::SpaceInformationPtr& si,
                            std::shared_ptr<const RiskLineIntegral> integral,
                            RiskObjectiveOptions options)
      : ob::OptimizationObjective(si), integral_(std::move(integral)), options_(options) {
    description_ = "Risk line integral";
    // J > 0 for any path of positive length, so the threshold 0 is never met: BIT* stops only
    // on its termination condition or when no better solution can exist.
    setCostThreshold(ob::Cost(0.0));
    setCostToGoHeuristic(&ob::goalRegionCostToGo);
  }

  ob::Cost stateCost(const ob::State* s) const override {
    return ob::Cost(integral_->stateCost(toEigen(s)));
  }

  ob::Cost motionCost(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost(integral_->motionCost(toEigen(s1), toEigen(s2)));
  }

  ob::Cost motionCostHeuristic(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost(RiskLineIntegral::motionCostHeuristic(toEigen(s1), toEigen(s2)));
  }

  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls) const override {
    if (options_.sampler == InformedSamplerKind::kOmplPathLengthDirect) {
      return std::make_shared<ob::PathLengthDirectInfSampler>(problem, max_calls);
    }
    return std::make_shared<SeededEllipseSampler>(problem, max_calls,
                                                  mixSeed(options_.seed, allocations_++));
  }

 private:
  std::shared_ptr<const RiskLineIntegral> integral_;
  RiskObjectiveOptions options_;
  mutable std::uint64_t allocations_ = 0;
};

class SeededPathLengthObjective : public ob::PathLengthOptimizationObjective {
 public:
  SeededPathLengthObjective(const ob::SpaceInformationPtr& si, RiskObjectiveOptions options)
      : ob::PathLengthOptimizationObjective(si), options_(options) {}

  // Strictly below the length, as for the risk objective (RiskLineIntegral::motionCostHeuristic):
  // with the exact distance BIT* prunes vertices of its own straight-line solutions.
  ob::Cost motionCostHeuristic(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost(RiskLineIntegral::motionCostHeuristic(toEigen(s1), toEigen(s2)));
  }

  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls) const override {
    if (options_.sampler == InformedSamplerKind::kOmplPathLengthDirect) {
      return ob::PathLengthOptimizationObjective::allocInformedStateSampler(problem, max_calls);
    }
    return std::make_shared<SeededEllipseSampler>(problem, max_calls,
                                                  mixSeed(options_.seed, allocations_++));
  }

 private:
  RiskObjectiveOptions options_;
  mutable std::uint64_t allocations_ = 0;
};

void requirePlanarRealVectorSpace(const ob::SpaceInformationPtr& si, const char* caller) {
  if (!si) throw std::invalid_argument(std::string(caller) + ": null space information");
  const auto* space = dynamic_cast<const ob::RealVectorStateSpace*>(si->getStateSpace().get());
  if (space == nullptr || space->getDimension() != 2u) {
    throw std::invalid_argument(std::string(caller) +
                                ": needs a 2-D ompl::base::RealVectorStateSpace");
  }
}

}  // namespace

std::shared_ptr<ob::OptimizationObjective> makePathLengthObjective(
    const std::shared_ptr<ob::SpaceInformation>& space_information, RiskObjectiveOptions options) {
  requirePlanarRealVectorSpace(space_information, "makePathLengthObjective");
  return std::make_shared<SeededPathLengthObjective>(space_information, options);
}

std::shared_ptr<ob::OptimizationObjective> makeRiskLineIntegralObjective(
    const std::shared_ptr<ob::SpaceInformation>& space_information,
    std::shared_ptr<const RiskLineIntegral> integral, RiskObjectiveOptions options) {
  requirePlanarRealVectorSpace(space_information, "makeRiskLineIntegralObjective");
  if (!integral) throw std::invalid_argument("makeRiskLineIntegralObjective: null integral");
  return std::make_shared<RiskLineIntegralObjective>(space_information, std::move(integral),
                                                     options);
}

}  // namespace riskplan
