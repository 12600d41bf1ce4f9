// Per-step replanning time of risk-aware iGPMP2.
//
//  BM_CarScenarioReplan: the shipped car scenario (paper experiment 2: 50 intervals, 5
//    interpolated checks per interval, risk factor on), closed loop; the sensor spacing is
//    shrunk so the GP grows to ~300 samples by the goal. One benchmark iteration is a whole
//    episode; counters give the median, p95 and max of the per-step replanning time (the
//    Ceres solve plus the dense collision check of the remaining plan). Target: median ≤ 10 ms.
//    A second argument sets planner.igpmp2.replan_budget_s (ms; 0 = unbounded), a third turns
//    the batched risk evaluation off (0) or leaves it on (1, the default; factors/risk_batch.h).
//  BM_ReferenceProblemReplan: the batch reference problem of bench_batch_planner (point
//    robot, circle at (5, 5), 50 states over 10 s, no risk), batch plan first, then 49
//    replans where the executed state is pushed 0.02 m sideways off the plan before each.
//    The original iGPMP2 (GTSAM iSAM2) takes 0.49 ms median, 1.43 ms max per replan.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double rank = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void BM_CarScenarioReplan(benchmark::State& state) {
  Scenario scenario = loadScenario(std::string(RISKPLAN_SOURCE_DIR) + "/data/scenarios/experiment2_car.yaml");
  scenario.sensor.spacing = state.range(0) / 1000.0;  // m
  if (state.range(1) > 0) scenario.planner.igpmp2.replan_budget_s = state.range(1) / 1000.0;
  ScenarioOverrides overrides;
  overrides.batch_risk_evaluations = state.range(2) != 0;
  double over_budget = 0;
  double median = 0, p95 = 0, max = 0, samples = 0, lm_median = 0;
  for (auto _ : state) {
    const EpisodeResult result = runScenario(scenario, overrides);
    std::vector<double> lm_ms;
    for (const StepRecord& r : result.steps) {
      if (r.step > 0 && r.update.replanned) lm_ms.push_back(r.update.solver_iterations);
    }
    over_budget = 0;
    for (const StepRecord& r : result.steps) {
      over_budget += r.update.note.find("replan budget") != std::string::npos;
    }
    median = result.metrics.planning_time_median_ms;
    p95 = result.metrics.planning_time_p95_ms;
    max = result.metrics.planning_time_max_ms;
    samples = static_cast<double>(result.metrics.num_samples);
    lm_median = lm_ms.empty() ? 0 : percentile(lm_ms, 0.5);
  }
  state.counters["replan_median_ms"] = median;
  state.counters["replan_p95_ms"] = p95;
  state.counters["replan_max_ms"] = max;
  state.counters["gp_samples_at_goal"] = samples;
  state.counters["lm_iterations_median"] = lm_median;
  state.counters["steps_budget_ran_out"] = over_budget;
  state.SetLabel(std::string(state.range(2) != 0 ? "batched" : "one solve per factor") +
                 (state.range(1) > 0 ? ", replan budget " + std::to_string(state.range(1)) + " ms"
                                     : ", unbounded"));
}
// {sample spacing in mm, replan budget in ms (0: unbounded), batched risk (1) or not (0)}:
// spacing 100 (the shipped scenario, ~120 samples), 40 (~300 samples); the budget bounds the
// tail (planning_time_* counts the whole decision step, so max may overrun by one LM iteration
// and the dense check).
BENCHMARK(BM_CarScenarioReplan)
    ->Args({100, 0, 1})
    ->Args({100, 0, 0})
    ->Args({40, 0, 1})
    ->Args({40, 0, 0})
    ->Args({100, 10, 1})
    ->Args({40, 10, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(false);

void BM_ReferenceProblemReplan(benchmark::State& state) {
  ObstacleSet obstacles;
  obstacles.circles.push_back({Eigen::Vector2d(5.0, 5.0), 1.5});
  const auto world = std::make_shared<const World>(
      makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200)));
  const RobotModel robot(RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}});
  IncrementalPlannerSettings settings;
  settings.optimizer.linear_solver =
      state.range(0) == 0 ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  std::vector<double> total_ms, solve_ms;
  bool all_usable = true;
  for (auto _ : state) {
    IncrementalGpmp2Planner planner(world, robot, settings, nullptr, Eigen::Vector2d(9, 9));
    planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()});
    for (int k = 1; k < planner.trajectory().numIntervals(); ++k) {
      const Trajectory& plan = planner.trajectory();
      RobotState executed{plan.time(k), plan.q(k), plan.qdot(k)};
      const Eigen::Vector2d v = plan.qdot(k);
      const Eigen::Vector2d sideways =
          v.norm() > 1e-9 ? Eigen::Vector2d(-v.y(), v.x()).normalized() : Eigen::Vector2d(0, 1);
      executed.q += 0.02 * sideways;  // the robot is 2 cm off the plan
      const PlanUpdate update = planner.update(executed);
      all_usable = all_usable && update.plan_usable;
      total_ms.push_back(1e3 * update.planning_time_s);
      solve_ms.push_back(1e3 * planner.lastResult().solver.solve_time_s);
    }
  }
  state.counters["replan_median_ms"] = percentile(total_ms, 0.5);
  state.counters["replan_p95_ms"] = percentile(total_ms, 0.95);
  state.counters["replan_max_ms"] = *std::max_element(total_ms.begin(), total_ms.end());
  state.counters["solve_only_median_ms"] = percentile(solve_ms, 0.5);
  state.counters["all_plans_usable"] = all_usable ? 1 : 0;
  state.SetLabel(state.range(0) == 0 ? "SPARSE_NORMAL_CHOLESKY" : "DENSE_QR");
}
BENCHMARK(BM_ReferenceProblemReplan)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5)
    ->Repetitions(3)->ReportAggregatesOnly(false);

}  // namespace
}  // namespace riskplan
