// Risk-aware BIT* on the paper's experiment 1 (10 × 10 m, two sources, start (1, 1), goal
// (9, 9), α = 30, CVaR β = 0.05, γ = 0.1, σ_n² = 0.5) with the GP after the robot's first 20
// samples (every 0.25 m along the straight line from the start, true hazard + noise, seed 42).
//
// BM_BitStarAnytime: one 3 s solve per repetition, each repetition with the next sampler seed;
// the best cost at 0.1, 0.3, 1 and 3 s is read from BIT*'s improvement history (an anytime
// planner returns at budget t what it holds at t), reported as counters, aggregated (median,
// mean, stddev) over the repetitions. gap_0.3s = J(0.3 s)/J(3 s) − 1. First arg 0: f from the
// GP (exact), 1: f from the GP through the lazy grid, 2: f from the true hazard (oracle);
// second arg: GP samples (20, or 20 + 80 at random positions). Budgets are wall-clock: on a
// loaded machine the CPU column shows how much of them the planner actually got.
//
// BM_MotionCost: one 1 m edge (21 evaluations of f at the 5 cm resolution) under the GP with
// 20, 100 or 200 samples; Arg 0: exact, 1: lazy grid.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/optim/risk_line_integral_objective.h"

namespace riskplan {
namespace {

constexpr double kAlpha = 30.0;
constexpr double kGamma = 0.1;
constexpr int kSamples = 20;
constexpr double kSampleSpacing = 0.25;  // m
constexpr double kMaxBudget = 3.0;       // s
constexpr int kRepetitions = 5;          // sampler seeds 1..5
const Eigen::Vector2d kStart(1.0, 1.0);
const Eigen::Vector2d kGoal(9.0, 9.0);

HazardSource sourceWithPeakAt(const Eigen::Vector2d& peak) {
  HazardSource s;
  s.centre = peak - Eigen::Vector2d(0.0, s.orbit_radius);  // phase 0: peak 1.5 m above
  return s;
}

struct Scene {
  World world = makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.1, 100, 100));
  RobotModel robot{RobotType::kPoint, {{0.2, {0.0, 0.0}}}};
  HazardField hazard{{sourceWithPeakAt({3.5, 4.5}), sourceWithPeakAt({6.5, 5.5})}};
  std::shared_ptr<GaussianProcess> gp;
  RiskCostParameters risk_parameters;

  Scene() {
    gp = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 1.0, 0.5});
    HazardSensor sensor(hazard, 0.5, 42);
    const Eigen::Vector2d direction = (kGoal - kStart).normalized();
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector2d p = kStart + k * kSampleSpacing * direction;
      gp->addSample(p, sensor.measure(p));
    }
    risk_parameters.alpha = kAlpha;
    risk_parameters.gamma = kGamma;
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// f of the true hazard: max(exp(−γ(α − g)), 1).
std::function<double(const Eigen::Vector2d&)> trueField(const HazardField& hazard) {
  return [hazard](const Eigen::Vector2d& x) {
    return std::max(std::exp(-kGamma * (kAlpha - hazard.value(x))), 1.0);
  };
}

double bestCostAt(const std::vector<std::pair<double, double>>& history, double t) {
  double best = std::nan("");
  for (const auto& [time, cost] : history) {
    if (time <= t) best = cost;
  }
  return best;
}

// GP with the scene's 20 samples plus (n − 20) readings at uniformly random positions, so the
// cost of one GP query (O(n²)) can be seen growing with the data set.
std::shared_ptr<GaussianProcess> gpWithSamples(int n) {
  const Scene& s = scene();
  auto gp = std::make_shared<GaussianProcess>(*s.gp);
  HazardSensor sensor(s.hazard, 0.5, 7);
  std::uint32_t lcg = 777;
  auto uniform = [&lcg] {
    lcg = 1664525u * lcg + 1013904223u;
    return (lcg >> 8) * (1.0 / 16777216.0);
  };
  for (int i = kSamples; i < n; ++i) {
    const Eigen::Vector2d p(10.0 * uniform(), 10.0 * uniform());
    gp->addSample(p, sensor.measure(p));
  }
  return gp;
}

void BM_BitStarAnytime(benchmark::State& state) {
  const Scene& s = scene();
  const auto gp = gpWithSamples(static_cast<int>(state.range(1)));
  const RiskCost risk(gp, s.risk_parameters);
  BitStarPlannerSettings settings;
  settings.budget_s = kMaxBudget;
  if (state.range(0) == 1) settings.integral.evaluation = RiskFieldEvaluation::kLazyGrid;
  if (state.range(0) == 2) settings.integral.field = trueField(s.hazard);
  // Repetition r of every configuration uses seed r + 1 (Google Benchmark runs the repetitions
  // of one configuration back to back).
  static int repetition = 0;
  settings.sampler.seed = static_cast<std::uint32_t>(repetition++ % kRepetitions + 1);
  BitStarSolution solution;
  for (auto _ : state) {
    BitStarPlanner planner(s.world, s.robot, risk, kGoal, settings);
    solution = planner.solve(kStart);
    benchmark::DoNotOptimize(solution.cost);
  }
  if (!solution.solved) {
    state.SkipWithError(solution.message.c_str());
    return;
  }
  // All costs under the planner's own f; for the oracle that is the true hazard's f.
  const double final_cost = bestCostAt(solution.cost_history, kMaxBudget);
  state.counters["cost_0.1s"] = bestCostAt(solution.cost_history, 0.1);
  state.counters["cost_0.3s"] = bestCostAt(solution.cost_history, 0.3);
  state.counters["cost_1s"] = bestCostAt(solution.cost_history, 1.0);
  state.counters["cost_3s"] = final_cost;
  state.counters["gap_0.3s"] = bestCostAt(solution.cost_history, 0.3) / final_cost - 1.0;
  // The final path judged by the exact GP cost and by the true hazard's f, across modes.
  const RiskLineIntegral exact_gp(risk);
  RiskLineIntegralSettings truth;
  truth.field = trueField(s.hazard);
  const RiskLineIntegral true_field(risk, truth);
  state.counters["exact_gp_cost_3s"] = exact_gp.pathCost(solution.path);
  state.counters["true_cost_3s"] = true_field.pathCost(solution.path);
  state.counters["length_m"] = solution.length_m;
  state.counters["iterations"] = solution.iterations;
  state.counters["f_evals_per_s"] =
      static_cast<double>(solution.cost_evaluations) / solution.planning_time_s;
  state.counters["gp_samples"] = static_cast<double>(gp->numSamples());
  static const char* const kLabels[] = {"gp-exact", "gp-lazy-grid-5cm", "true-field"};
  state.SetLabel(kLabels[state.range(0)]);
}
// {f source, GP samples}: the brief's 20-sample GP, and a 100-sample GP (later in an episode).
BENCHMARK(BM_BitStarAnytime)
    ->Args({0, 20})
    ->Args({1, 20})
    ->Args({2, 20})
    ->Args({0, 100})
    ->Args({1, 100})
    ->Iterations(1)
    ->Repetitions(kRepetitions)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kSecond);

void BM_MotionCost(benchmark::State& state) {
  const Scene& s = scene();
  RiskLineIntegralSettings settings;
  if (state.range(0) == 1) settings.evaluation = RiskFieldEvaluation::kLazyGrid;
  const auto gp = gpWithSamples(static_cast<int>(state.range(1)));
  const RiskLineIntegral integral(RiskCost(gp, s.risk_parameters), settings);
  // Edges of 1 m at random positions, so the grid is measured with a realistic hit rate.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> edges;
  std::uint32_t lcg = 12345;
  auto uniform = [&lcg] {
    lcg = 1664525u * lcg + 1013904223u;
    return (lcg >> 8) * (1.0 / 16777216.0);
  };
  for (int i = 0; i < 4096; ++i) {
    const Eigen::Vector2d a(0.5 + 9.0 * uniform(), 0.5 + 9.0 * uniform());
    const double angle = 6.283185307179586 * uniform();
    edges.emplace_back(a, a + Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [a, b] = edges[i++ % edges.size()];
    benchmark::DoNotOptimize(integral.motionCost(a, b));
  }
  state.SetLabel(state.range(0) == 1 ? "lazy-grid-5cm" : "exact");
  state.counters["gp_samples"] = static_cast<double>(gp->numSamples());
  state.counters["exact_evals_per_edge"] =
      static_cast<double>(integral.exactEvaluations()) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MotionCost)
    ->ArgsProduct({{0, 1}, {20, 100, 200}})
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace riskplan
