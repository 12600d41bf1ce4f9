// The line-integral cost J = ∫ f ds (docs/math.md#line-integral) as BIT* sees it: the edge
// quadrature against an independent fine integration, admissibility of the Euclidean heuristic,
// the lazy risk grid's error, and BIT*'s reported path cost against the integral along its path.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/optim/risk_line_integral_objective.h"
#include "test_bitstar_fixtures.h"

namespace riskplan {
namespace {

using namespace bitstar_test;

// Simpson on ≤ 5 cm steps against a 2 mm trapezoid, on edges through a 100-high peak where f
// reaches e^7 (measured worst ~3e-4; a 5 cm trapezoid would give ~7e-3).
constexpr double kQuadratureTolerance = 0.01;  // relative
constexpr double kUnitCostTolerance = 1e-12;   // relative, J = L when f ≡ 1
constexpr double kAdmissibilitySlack = 1e-12;  // m, round-off
constexpr double kGridTolerance = 0.01;        // relative, lazy grid vs exact per edge
constexpr double kPathCostTolerance = 0.01;    // relative, BIT*'s J vs independent integral
constexpr double kFineStep = 2e-3;             // m, the independent integration's step
constexpr double kRiskyEdgeFraction = 0.8;     // of random edges with J > 1.01 L

class RiskLineIntegralTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The GP has seen the hidden source at (5, 5) on a 0.5 m grid over [3, 7]²: a peak of
    // r ≈ 100 (f ≈ e^7) in the middle, f = 1 on the seen flat ring, prior (f ≈ e^1.1) outside.
    gp_ = gpFromGrid(hiddenSourceHazard(), 3.0, 7.0, 0.5);
    cost_ = std::make_unique<RiskCost>(gp_, experimentRiskParameters());
  }

  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> randomPairs(int count,
                                                                       unsigned seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> coordinate(0.0, 10.0);
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
    for (int i = 0; i < count; ++i) {
      pairs.emplace_back(Eigen::Vector2d(coordinate(rng), coordinate(rng)),
                         Eigen::Vector2d(coordinate(rng), coordinate(rng)));
    }
    return pairs;
  }

  std::shared_ptr<GaussianProcess> gp_;
  std::unique_ptr<RiskCost> cost_;
};

TEST_F(RiskLineIntegralTest, RejectsInvalidSettings) {
  RiskLineIntegralSettings bad;
  bad.resolution_m = 0.0;
  EXPECT_THROW(RiskLineIntegral(*cost_, bad), std::invalid_argument);
  bad.resolution_m = std::nan("");
  EXPECT_THROW(RiskLineIntegral(*cost_, bad), std::invalid_argument);
  RiskLineIntegralSettings bad_grid;
  bad_grid.evaluation = RiskFieldEvaluation::kLazyGrid;
  bad_grid.grid_spacing_m = -1.0;
  EXPECT_THROW(RiskLineIntegral(*cost_, bad_grid), std::invalid_argument);
}

TEST_F(RiskLineIntegralTest, StateCostIsTheRiskCost) {
  const RiskLineIntegral integral(*cost_);
  for (const auto& [a, b] : randomPairs(50, 3)) {
    EXPECT_DOUBLE_EQ(integral.stateCost(a), cost_->evaluate(a, false).cost);
    EXPECT_GE(integral.stateCost(b), 1.0);
  }
  EXPECT_GT(integral.stateCost({5.0, 5.0}), std::exp(6.0));  // the peak is seen
}

TEST_F(RiskLineIntegralTest, UnitCostGivesTheLength) {
  RiskCostParameters lenient = experimentRiskParameters();
  lenient.alpha = 1e4;  // never violated: f ≡ 1
  const RiskLineIntegral integral(RiskCost(gp_, lenient));
  for (const auto& [a, b] : randomPairs(100, 5)) {
    const double length = (b - a).norm();
    EXPECT_NEAR(integral.motionCost(a, b), length, kUnitCostTolerance * length);
  }
  EXPECT_EQ(integral.motionCost({1.0, 2.0}, {1.0, 2.0}), 0.0);
}

TEST_F(RiskLineIntegralTest, MotionCostMatchesFineIntegration) {
  const RiskLineIntegral integral(*cost_);
  double worst = 0.0;
  for (const auto& [a, b] : randomPairs(100, 7)) {
    const double reference = fineLineIntegral(*cost_, {a, b}, kFineStep);
    const double relative = std::abs(integral.motionCost(a, b) - reference) / reference;
    worst = std::max(worst, relative);
  }
  EXPECT_LT(worst, kQuadratureTolerance);
  std::printf("worst relative quadrature error on random edges: %.2e\n", worst);
  // Edges straight through the peak, where f changes fastest.
  for (const auto& [a, b] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{0.5, 5.0}, {9.5, 5.0}}, {{5.0, 0.5}, {5.0, 9.5}}, {{2.0, 2.5}, {8.0, 7.0}}}) {
    const double reference = fineLineIntegral(*cost_, {a, b}, kFineStep);
    const double j = integral.motionCost(a, b);
    EXPECT_NEAR(j, reference, kQuadratureTolerance * reference);
    std::printf("through the peak: J %.2f, reference %.2f, relative error %.2e\n", j, reference,
                std::abs(j - reference) / reference);
  }
}

TEST_F(RiskLineIntegralTest, LongEdgesAreSampledAsFinelyAsShortOnes) {
  // A narrow peak (ℓ = 0.25 m, seen on a 0.1 m grid): f > 1 on only ~0.7 m of a 9 m edge.
  HazardSource narrow = sourceWithPeakAt({5.0, 5.0});
  narrow.width_x = 0.3;
  narrow.width_y = 0.3;
  const HazardField field({narrow});
  const auto gp = gpFromGrid(field, 4.0, 6.0, 0.1, {400.0, 0.25, kNoiseVariance});
  const RiskCost cost(gp, experimentRiskParameters());
  RiskLineIntegralSettings settings;
  settings.resolution_m = 0.05;
  const RiskLineIntegral integral(cost, settings);
  const Eigen::Vector2d a(5.0, 0.5), b(5.0, 9.5);
  integral.resetCounters();
  const double j = integral.motionCost(a, b);
  const auto segments = static_cast<std::uint64_t>(std::ceil((b - a).norm() / 0.05));
  EXPECT_EQ(segments, 180u);
  EXPECT_EQ(integral.evaluations(), segments + 1);  // ceil(L/h) segments, n + 1 evaluations
  const double reference = fineLineIntegral(cost, {a, b});
  EXPECT_NEAR(j, reference, kQuadratureTolerance * reference);
  // The peak contributes: the whole edge costs clearly more than the peak-free one beside it.
  EXPECT_GT(j, integral.motionCost({2.0, 0.5}, {2.0, 9.5}) + 10.0);
}

TEST_F(RiskLineIntegralTest, EuclideanHeuristicIsAdmissible) {
  for (const RiskFieldEvaluation evaluation :
       {RiskFieldEvaluation::kExact, RiskFieldEvaluation::kLazyGrid}) {
    RiskLineIntegralSettings settings;
    settings.evaluation = evaluation;
    const RiskLineIntegral integral(*cost_, settings);
    int strictly_above = 0;
    constexpr int kPairs = 1000;
    for (const auto& [a, b] : randomPairs(kPairs, 11)) {
      const double heuristic = RiskLineIntegral::motionCostHeuristic(a, b);
      const double cost = integral.motionCost(a, b);
      EXPECT_LE(heuristic, cost + kAdmissibilitySlack);
      if (cost > 1.01 * heuristic) ++strictly_above;
    }
    // Not vacuous: most edges cross risky ground, where the heuristic is strictly below J.
    EXPECT_GT(strictly_above, kRiskyEdgeFraction * kPairs);
  }
}

// On risk-free ground (f = 1) an edge costs its length, and the heuristic stays strictly
// below it by far more than rounding: with a heuristic equal to the cost up to rounding,
// BIT* pruned vertices of its own solution and then followed their null parents (segfault).
TEST_F(RiskLineIntegralTest, HeuristicIsStrictlyBelowTheCostOfARiskFreeEdge) {
  auto flat_gp = std::make_shared<GaussianProcess>(GpHyperparameters{100.0, 1.0, kNoiseVariance});
  const RiskCost flat(flat_gp, experimentRiskParameters());  // prior CVaR ≈ 20.6 < α: f = 1
  const RiskLineIntegral integral(flat);
  for (const auto& [a, b] : randomPairs(1000, 13)) {
    const double length = (b - a).norm();
    const double cost = integral.motionCost(a, b);
    ASSERT_NEAR(cost, length, 1e-12 * length);
    EXPECT_LT(RiskLineIntegral::motionCostHeuristic(a, b), cost - 1e-7 * length);
  }
}

TEST_F(RiskLineIntegralTest, LazyGridMatchesExactAndFollowsTheGp) {
  RiskLineIntegralSettings grid_settings;
  grid_settings.evaluation = RiskFieldEvaluation::kLazyGrid;
  grid_settings.grid_spacing_m = 0.05;
  const RiskLineIntegral grid(*cost_, grid_settings);
  const RiskLineIntegral exact(*cost_);
  double worst = 0.0;
  const auto pairs = randomPairs(200, 13);
  for (const auto& [a, b] : pairs) {
    const double e = exact.motionCost(a, b);
    worst = std::max(worst, std::abs(grid.motionCost(a, b) - e) / e);
  }
  EXPECT_LT(worst, kGridTolerance);
  std::printf("worst relative lazy-grid error on random edges: %.2e\n", worst);
  // Cached: the same edges again need no GP query.
  const std::uint64_t filled = grid.exactEvaluations();
  for (const auto& [a, b] : pairs) grid.motionCost(a, b);
  EXPECT_EQ(grid.exactEvaluations(), filled);

  // A new sample invalidates the cached nodes.
  const Eigen::Vector2d p(1.5, 8.5);
  const double before = grid.stateCost(p);
  gp_->addSample(p, 90.0);
  EXPECT_GT(grid.stateCost(p), 10.0 * before);
  EXPECT_NEAR(grid.stateCost(p), exact.stateCost(p), kGridTolerance * exact.stateCost(p));
}

TEST(PathLengthEllipsePoint, IsUniformOnTheInformedSet) {
  // Against rejection sampling of the same set from a bounding disc: the area fractions of a
  // few regions agree (n = 40000 per side: a proportion's σ ≤ 0.0025).
  constexpr int kDraws = 40000;
  constexpr double kFractionTolerance = 0.015;
  const Eigen::Vector2d s(1.0, 2.0), g(8.0, 6.0);
  const double c = 1.25 * (g - s).norm();
  const Eigen::Vector2d m = 0.5 * (s + g);
  auto inside = [&](const Eigen::Vector2d& x) { return (x - s).norm() + (x - g).norm() <= c; };
  const std::vector<std::function<bool(const Eigen::Vector2d&)>> regions = {
      [](const Eigen::Vector2d& x) { return x.x() < 3.5; },
      [](const Eigen::Vector2d& x) { return x.y() > 5.0; },
      [&](const Eigen::Vector2d& x) { return (x - m).norm() < 2.0; },
      [&](const Eigen::Vector2d& x) { return (x - m).norm() > 3.5; }};
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> mapped(regions.size(), 0), reference(regions.size(), 0);
  for (int i = 0; i < kDraws; ++i) {
    const double u1 = unit(rng);
    const double u2 = unit(rng);
    const Eigen::Vector2d x = pathLengthEllipsePoint(s, g, c, u1, u2);
    EXPECT_LE((x - s).norm() + (x - g).norm(), c * (1.0 + 1e-12));
    for (std::size_t r = 0; r < regions.size(); ++r) mapped[r] += regions[r](x) ? 1 : 0;
  }
  for (int accepted = 0; accepted < kDraws;) {
    const Eigen::Vector2d x =
        m + 0.5 * c * Eigen::Vector2d(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0);
    if (!inside(x)) continue;
    ++accepted;
    for (std::size_t r = 0; r < regions.size(); ++r) reference[r] += regions[r](x) ? 1 : 0;
  }
  for (std::size_t r = 0; r < regions.size(); ++r) {
    EXPECT_NEAR(static_cast<double>(mapped[r]) / kDraws, static_cast<double>(reference[r]) / kDraws,
                kFractionTolerance)
        << "region " << r;
  }
}

TEST_F(RiskLineIntegralTest, BitStarPathCostIsTheLineIntegralAlongItsPath) {
  BitStarPlannerSettings settings;
  settings.budget_s = 30.0;  // the iteration cap binds
  settings.max_iterations = 3000;
  settings.sampler.seed = 21;
  BitStarPlanner planner(makeOpenWorld(), pointRobot(), *cost_, kGoal, settings);
  const BitStarSolution solution = planner.solve(kStart);
  ASSERT_TRUE(solution.solved) << solution.message;
  ASSERT_GE(solution.path.size(), 2u);
  EXPECT_EQ(solution.path.front(), kStart);
  EXPECT_EQ(solution.path.back(), kGoal);
  const double reference = fineLineIntegral(*cost_, solution.path);
  EXPECT_NEAR(solution.cost, reference, kPathCostTolerance * reference);
  EXPECT_NEAR(planner.integral().pathCost(solution.path), solution.cost, 1e-9 * solution.cost);
  // The peak on the diagonal is avoided: J is far below the straight line's.
  EXPECT_LT(solution.cost, 0.5 * fineLineIntegral(*cost_, {kStart, kGoal}));
  EXPECT_GE(solution.cost, solution.length_m);
  EXPECT_GT(solution.cost_evaluations, 0u);
  EXPECT_FALSE(solution.cost_history.empty());
}

}  // namespace
}  // namespace riskplan
