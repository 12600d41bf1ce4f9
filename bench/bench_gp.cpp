// GP append and posterior-query timings at n = 100, 500, 2000 samples.
//   BM_GpAppend:            one addSample() to a GP holding n samples. A paused-timer copy of
//                           the n-sample GP is restored every max(1, n/64) appends, so the GP
//                           holds n to n + 1.6 % samples; capacity never grows inside a batch
//                           (doubling growth is amortised and not in these figures).
//   BM_GpPredict:           predict(x, with_gradient = true).
//   BM_GpPredictNoGradient: predict(x, false).
//   BM_RiskCostExact:       RiskCost::evaluate with the exact gradient (CVaR, β = 0.05).
//   BM_RiskCostConservative: same with the conservative gradient (needs Cov[∂g/∂x]).
//   BM_FactorSolvePacked / BM_FactorSolveDense: one forward solve L v = k with the GP's packed,
//                           exact-size factor against Eigen's dense triangular solve on the
//                           same L held as an n×n matrix (the layout it replaced), n = 300,
//                           1 000, 3 000; counter factor_MB: the bytes each layout holds.
//   BM_RiskWindowOneByOne / BM_RiskWindowBatched: f and ∇f (exact, CVaR β = 0.05) at the 301
//                           risk points of one car window (51 support + 250 interpolated, on a
//                           line across the square), n = 300, 1 000, 3 000: evaluateCost per
//                           point against evaluateCostMany (one multi-right-hand-side solve,
//                           docs/math.md#risk-batch). Here s_f = 20 puts the bound above α
//                           everywhere, so the skip rule settles nothing: the solve's worst case.
// Query points lie inside the sampled square with the constraint violated at some of them.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {
namespace {

constexpr double kSide = 10.0;  // samples on [0, 10]² m, ℓ = 1 m

std::shared_ptr<GaussianProcess> buildGp(int n) {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> uniform(0.0, kSide);
  std::normal_distribution<double> noise(0.0, 0.7);
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 1.0, 0.5});
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p(uniform(rng), uniform(rng));
    const double g = 100.0 * std::exp(-(p - Eigen::Vector2d(5.0, 5.0)).squaredNorm() / 2.0);
    gp->addSample(p, g + noise(rng));
  }
  return gp;
}

// Built once per size: each benchmark repetition would otherwise rebuild it.
std::shared_ptr<GaussianProcess> makeGp(int n) {
  static std::map<int, std::shared_ptr<GaussianProcess>> cache;
  auto& gp = cache[n];
  if (gp == nullptr) gp = buildGp(n);
  return gp;
}

std::vector<Eigen::Vector2d> queryPoints() {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> uniform(0.0, kSide);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 256; ++i) points.emplace_back(uniform(rng), uniform(rng));
  return points;
}

void BM_GpAppend(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int batch = std::max(1, n / 64);
  const auto base = makeGp(n);
  const std::vector<Eigen::Vector2d> points = queryPoints();
  std::size_t next = 0;
  GaussianProcess gp = *base;
  int appended = 0;
  for (auto _ : state) {
    if (appended == batch) {
      state.PauseTiming();
      gp = *base;
      appended = 0;
      state.ResumeTiming();
    }
    gp.addSample(points[next++ % points.size()], 10.0);
    ++appended;
    benchmark::DoNotOptimize(gp.numSamples());
    benchmark::ClobberMemory();
  }
  state.SetLabel("n=" + std::to_string(n));
}

void BM_GpPredict(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto gp = makeGp(n);
  const std::vector<Eigen::Vector2d> points = queryPoints();
  std::size_t next = 0;
  for (auto _ : state) {
    const GpPrediction prediction = gp->predict(points[next++ % points.size()], true);
    benchmark::DoNotOptimize(prediction);
  }
  state.SetLabel("n=" + std::to_string(n));
}

void BM_GpPredictNoGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto gp = makeGp(n);
  const std::vector<Eigen::Vector2d> points = queryPoints();
  std::size_t next = 0;
  for (auto _ : state) {
    const GpPrediction prediction = gp->predict(points[next++ % points.size()], false);
    benchmark::DoNotOptimize(prediction);
  }
  state.SetLabel("n=" + std::to_string(n));
}

void riskCostBenchmark(benchmark::State& state, RiskGradientForm form) {
  const int n = static_cast<int>(state.range(0));
  RiskCostParameters parameters;
  parameters.gradient_form = form;
  const RiskCost cost(makeGp(n), parameters);
  const std::vector<Eigen::Vector2d> points = queryPoints();
  std::size_t next = 0;
  for (auto _ : state) {
    const RiskCostValue value = cost.evaluate(points[next++ % points.size()], true);
    benchmark::DoNotOptimize(value);
  }
  state.SetLabel("n=" + std::to_string(n));
}

void BM_RiskCostExact(benchmark::State& state) {
  riskCostBenchmark(state, RiskGradientForm::kExact);
}
void BM_RiskCostConservative(benchmark::State& state) {
  riskCostBenchmark(state, RiskGradientForm::kConservative);
}

// The skip rule (docs/math.md#risk-skip) on a belief like the shipped scenarios': s_f² = 196,
// so the prior risk of unexplored space (CVaR_0.05: 28.9) is under α = 30, readings of one
// source of gain 60 at the centre of the field. evaluate() against evaluateCost() (f and ∇f
// only) at the same 256 uniform query points; counter: the fraction of them the rule skips.
std::shared_ptr<GaussianProcess> makeShippedLikeGp(int n) {
  static std::map<int, std::shared_ptr<GaussianProcess>> cache;
  auto& gp = cache[n];
  if (gp != nullptr) return gp;
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> uniform(0.0, kSide);
  std::normal_distribution<double> noise(0.0, 0.7);
  gp = std::make_shared<GaussianProcess>(GpHyperparameters{196.0, 1.0, 0.5});
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p(uniform(rng), uniform(rng));
    gp->addSample(p, 60.0 * std::exp(-(p - Eigen::Vector2d(5.0, 5.0)).squaredNorm() / 2.0) +
                         noise(rng));
  }
  return gp;
}

void skipRuleBenchmark(benchmark::State& state, bool cost_only) {
  const int n = static_cast<int>(state.range(0));
  const auto gp = makeShippedLikeGp(n);
  const RiskCost cost(gp, RiskCostParameters{});
  const std::vector<Eigen::Vector2d> points = queryPoints();
  std::size_t next = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = points[next++ % points.size()];
    const RiskCostValue value = cost_only ? cost.evaluateCost(p, true) : cost.evaluate(p, true);
    benchmark::DoNotOptimize(value);
  }
  int skipped = 0;
  for (const Eigen::Vector2d& p : points) {
    skipped += gp->predictMean(p) + cost.metric().coefficient() * 14.0 <= cost.parameters().alpha;
  }
  state.counters["skipped"] = static_cast<double>(skipped) / static_cast<double>(points.size());
  state.SetLabel("n=" + std::to_string(n));
}

void BM_RiskCostEvaluatePriorUnderAlpha(benchmark::State& state) { skipRuleBenchmark(state, false); }
void BM_RiskCostEvaluateCostPriorUnderAlpha(benchmark::State& state) {
  skipRuleBenchmark(state, true);
}

// An SPD kernel matrix's factor over n uniform points, and one right-hand side.
struct FactorProblem {
  detail::PackedLowerTriangle packed;
  Eigen::MatrixXd dense;
  Eigen::VectorXd rhs;
};
const FactorProblem& factorProblem(int n) {
  static std::map<int, FactorProblem> cache;
  auto found = cache.find(n);
  if (found != cache.end()) return found->second;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, kSide);
  std::vector<Eigen::Vector2d> x(static_cast<std::size_t>(n));
  for (auto& p : x) p = Eigen::Vector2d(uniform(rng), uniform(rng));
  Eigen::MatrixXd k(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) k(i, j) = 196.0 * std::exp(-0.5 * (x[i] - x[j]).squaredNorm());
  }
  k.diagonal().array() += 0.5;
  FactorProblem problem;
  problem.dense = Eigen::MatrixXd(k.llt().matrixL());
  problem.packed.assign(problem.dense);
  problem.rhs = k.col(n / 2);
  return cache.emplace(n, std::move(problem)).first->second;
}

void BM_FactorSolvePacked(benchmark::State& state) {
  const FactorProblem& problem = factorProblem(static_cast<int>(state.range(0)));
  Eigen::VectorXd v;
  for (auto _ : state) {
    v = problem.rhs;
    problem.packed.solveInPlace(v);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["factor_MB"] = static_cast<double>(problem.packed.allocatedBytes()) / 1e6;
  state.SetLabel("n=" + std::to_string(state.range(0)));
}

void BM_FactorSolveDense(benchmark::State& state) {
  const FactorProblem& problem = factorProblem(static_cast<int>(state.range(0)));
  Eigen::VectorXd v;
  for (auto _ : state) {
    v = problem.rhs;
    problem.dense.triangularView<Eigen::Lower>().solveInPlace(v);
    benchmark::DoNotOptimize(v.data());
  }
  // The replaced layout: capacity doubling from 16, capacity² doubles.
  double capacity = 16.0;
  while (capacity < static_cast<double>(state.range(0))) capacity *= 2.0;
  state.counters["factor_MB"] = 8.0 * capacity * capacity / 1e6;
  state.SetLabel("n=" + std::to_string(state.range(0)));
}

std::vector<Eigen::Vector2d> windowPoints() {
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k <= 300; ++k) points.emplace_back(0.5 + 9.0 * k / 300.0, 4.0 + 2.0 * k / 300.0);
  return points;
}

void BM_RiskWindowOneByOne(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RiskCost cost(makeGp(n), RiskCostParameters{});
  const std::vector<Eigen::Vector2d> points = windowPoints();
  for (auto _ : state) {
    for (const Eigen::Vector2d& p : points) benchmark::DoNotOptimize(cost.evaluateCost(p, true));
  }
  state.SetLabel("n=" + std::to_string(n) + ", 301 points");
}

void BM_RiskWindowBatched(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RiskCost cost(makeGp(n), RiskCostParameters{});
  const std::vector<Eigen::Vector2d> points = windowPoints();
  for (auto _ : state) benchmark::DoNotOptimize(cost.evaluateCostMany(points, true));
  state.SetLabel("n=" + std::to_string(n) + ", 301 points");
}

#define RISKPLAN_FACTOR_SIZES(bench)  \
  BENCHMARK(bench)                    \
      ->Arg(300)                      \
      ->Arg(1000)                     \
      ->Arg(3000)                     \
      ->Unit(benchmark::kMicrosecond) \
      ->Repetitions(5)                \
      ->ReportAggregatesOnly(true)
RISKPLAN_FACTOR_SIZES(BM_FactorSolvePacked);
RISKPLAN_FACTOR_SIZES(BM_FactorSolveDense);
RISKPLAN_FACTOR_SIZES(BM_RiskWindowOneByOne);
RISKPLAN_FACTOR_SIZES(BM_RiskWindowBatched);

#define RISKPLAN_GP_SIZES(bench)      \
  BENCHMARK(bench)                    \
      ->Arg(100)                      \
      ->Arg(500)                      \
      ->Arg(2000)                     \
      ->Unit(benchmark::kMicrosecond) \
      ->Repetitions(5)                \
      ->ReportAggregatesOnly(true)

RISKPLAN_GP_SIZES(BM_GpAppend);
RISKPLAN_GP_SIZES(BM_GpPredict);
RISKPLAN_GP_SIZES(BM_GpPredictNoGradient);
RISKPLAN_GP_SIZES(BM_RiskCostExact);
RISKPLAN_GP_SIZES(BM_RiskCostConservative);
RISKPLAN_GP_SIZES(BM_RiskCostEvaluatePriorUnderAlpha);
RISKPLAN_GP_SIZES(BM_RiskCostEvaluateCostPriorUnderAlpha);

}  // namespace
}  // namespace riskplan
