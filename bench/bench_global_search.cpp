// Global search time on the reference world (10 m × 10 m, central disc of radius 1.5 m) with a
// GP-like risk cost (three smooth bumps, one of them beside the obstacle), from (1, 1) to
// (9, 9), at 0.2 / 0.1 / 0.05 m resolution, for 1 and 4 candidates. The budget is generous so
// the full search is timed. Counters: augmented states popped, cost evaluations, paths.

#include <benchmark/benchmark.h>

#include <cmath>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/world.h"
#include "riskplan/optim/global_search.h"

namespace riskplan {
namespace {

const World& referenceWorld() {
  static const World world = [] {
    ObstacleSet obstacles;
    obstacles.circles.push_back(CircleObstacle{Eigen::Vector2d(5.0, 5.0), 1.5});
    return makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200));
  }();
  return world;
}

double gpLikeCost(const Eigen::Vector2d& p) {
  const Eigen::Vector2d sources[3] = {{3.5, 6.5}, {6.0, 2.5}, {7.5, 7.5}};
  const double amplitudes[3] = {8.0, 4.0, 3.0};
  double f = 1.0;
  for (int k = 0; k < 3; ++k) {
    f += amplitudes[k] * std::exp(-(p - sources[k]).squaredNorm() / (2.0 * 0.7 * 0.7));
  }
  return f;
}

void BM_GlobalSearch(benchmark::State& state) {
  GlobalSearchSettings settings;
  settings.resolution_m = state.range(0) / 1000.0;
  settings.max_candidates = static_cast<int>(state.range(1));
  settings.clearance_m = 0.3;
  settings.time_budget_s = 10.0;
  GlobalSearchResult result;
  for (auto _ : state) {
    result = globalSearch(referenceWorld(), gpLikeCost, {1.0, 1.0}, {9.0, 9.0}, settings);
    benchmark::DoNotOptimize(result.paths.data());
  }
  if (!result.ok()) state.SkipWithError(result.message.c_str());
  state.counters["expansions"] = static_cast<double>(result.expansions);
  state.counters["evaluations"] = static_cast<double>(result.cost_evaluations);
  state.counters["paths"] = static_cast<double>(result.paths.size());
  state.counters["best_cost"] = result.paths.empty() ? 0.0 : result.paths.front().cost;
}

BENCHMARK(BM_GlobalSearch)
    ->ArgNames({"res_mm", "candidates"})
    ->ArgsProduct({{200, 100, 50}, {1, 4}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace riskplan
