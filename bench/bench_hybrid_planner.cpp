// One global-search event of the hybrid planner (HybridPlanner::repair from rest: the search on
// the belief and the batch solves of its candidates), against iGPMP2's own repair from the
// same state, on a 10 m × 10 m free world with one source on the start–goal line, for GP sizes
// n = 100, 300, 1000 (readings spread over the world on a Halton sequence, noise-free) and 1
// or 3 candidates. Counters: candidates optimised and passed, the search's grid cells.

#include <benchmark/benchmark.h>

#include <memory>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/hybrid_planner.h"
#include "riskplan/optim/plan_check.h"

namespace riskplan {
namespace {

double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

struct Problem {
  std::shared_ptr<const World> world = std::make_shared<const World>(
      makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
  RobotModel robot{RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}}};
  std::shared_ptr<GaussianProcess> gp;
  std::shared_ptr<const RiskCost> planning_risk;
  std::shared_ptr<const PlanCheck> check;

  explicit Problem(int samples) {
    HazardSource source;
    source.gain = 80.0;
    source.centre = Eigen::Vector2d(5.0, 5.0);
    source.width_x = source.width_y = 0.8;
    source.orbit_radius = 0.0;
    const HazardField hazard({source});
    GpHyperparameters h;
    h.signal_variance = 196.0;
    h.noise_variance = 0.05;
    gp = std::make_shared<GaussianProcess>(h);
    for (int i = 1; i <= samples; ++i) {
      const Eigen::Vector2d p(10.0 * halton(i, 2), 10.0 * halton(i, 3));
      gp->addSample(p, hazard.value(p));
    }
    RiskCostParameters r;
    r.alpha = 30.0;
    const auto check_risk = std::make_shared<const RiskCost>(gp, r);
    r.alpha = 29.9;
    planning_risk = std::make_shared<const RiskCost>(gp, r);
    PlanCheckSettings c;
    c.alpha = 30.0;
    check = std::make_shared<const PlanCheck>(world, robot, c, check_risk);
  }

  HybridPlannerSettings settings(int candidates) const {
    HybridPlannerSettings s;
    s.local.optimizer.num_intervals = 50;
    s.local.optimizer.total_time_s = 12.0;
    s.local.nominal_speed_mps = 0.8;
    s.search.max_candidates = candidates;
    s.search.time_budget_s = 60.0;  // the whole search is timed
    return s;
  }
};

const RobotState kAtRest{0.0, Eigen::Vector2d(1.0, 5.0), Eigen::Vector2d::Zero()};

// Times planner.repair from rest at the start (the same state every iteration).
PlanUpdate timeRepairs(benchmark::State& state, const Problem& problem, OnlinePlanner& planner) {
  planner.start(kAtRest);
  const PlanAcceptor accept = [&](const std::vector<ReferenceSample>& plan) {
    return problem.check->check(plan, kAtRest.t, kAtRest.t + 0.24).accepted;
  };
  PlanUpdate update;
  for (auto _ : state) {
    update = planner.repair(kAtRest, accept);
    benchmark::DoNotOptimize(update.plan.data());
  }
  return update;
}

void BM_HybridSearchEvent(benchmark::State& state) {
  const Problem problem(static_cast<int>(state.range(0)));
  HybridPlanner planner(problem.world, problem.robot,
                        problem.settings(static_cast<int>(state.range(1))), problem.planning_risk,
                        Eigen::Vector2d(9.0, 5.0), problem.check);
  const PlanUpdate update = timeRepairs(state, problem, planner);
  if (!update.global_search) {
    state.SkipWithError("no global search ran");
    return;
  }
  state.counters["candidates"] = update.global_search->candidates;
  state.counters["passed"] = update.global_search->passed;
}

void BM_Igpmp2RepairSameState(benchmark::State& state) {
  const Problem problem(static_cast<int>(state.range(0)));
  IncrementalGpmp2Planner planner(problem.world, problem.robot, problem.settings(1).local,
                                  problem.planning_risk, Eigen::Vector2d(9.0, 5.0));
  state.counters["usable"] = timeRepairs(state, problem, planner).plan_usable ? 1.0 : 0.0;
}

BENCHMARK(BM_HybridSearchEvent)
    ->ArgNames({"n", "candidates"})
    ->ArgsProduct({{100, 300, 1000}, {1, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Igpmp2RepairSameState)
    ->ArgNames({"n"})
    ->Arg(100)
    ->Arg(300)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace riskplan
