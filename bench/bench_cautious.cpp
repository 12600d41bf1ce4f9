// Cautious mode's decision (docs/math.md#cautious-mode) on a 10 m × 10 m free world, GP prior
// s_f² = 400, ℓ = 1 (prior risk 41.3 > α = 30): the robot has walked from (1, 1) toward (9, 9)
// and sensed n zero readings along a meandering strip (a walked path, not a world-wide cloud:
// the classification evaluates the posterior only within 3.5 ℓ of samples). Timed:
//   BM_FrontierTarget   classifyCells + cost-to-go + target + route (frontierTarget), at the
//                       grid resolutions 0.1 ℓ (the scenarios' choice) and 0.25 ℓ;
//   BM_CautiousDecision CautiousPlanner::repair at rest: the target and one solve of its plan.
// Counters: certified area (m²), grid cells.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/cautious_planner.h"
#include "riskplan/optim/certified_set.h"
#include "riskplan/optim/plan_check.h"

namespace riskplan {
namespace {

constexpr double kAlpha = 30.0;

struct Problem {
  std::shared_ptr<const World> world = std::make_shared<const World>(
      makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
  RobotModel robot{RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}}};
  std::shared_ptr<GaussianProcess> gp;
  std::shared_ptr<const RiskCost> risk;
  std::shared_ptr<const PlanCheck> check;
  Eigen::Vector2d robot_at = Eigen::Vector2d::Zero();

  explicit Problem(int samples) {
    GpHyperparameters h;
    h.signal_variance = 400.0;
    h.noise_variance = 0.5;
    gp = std::make_shared<GaussianProcess>(h);
    // A path of n readings 0.1 m apart from (1, 1), winding about the diagonal.
    Eigen::Vector2d p(1.0, 1.0);
    for (int i = 0; i < samples; ++i) {
      const double s = 0.1 * i;
      const Eigen::Vector2d along = Eigen::Vector2d(1.0, 1.0).normalized();
      const Eigen::Vector2d across(-along.y(), along.x());
      p = Eigen::Vector2d(1.0, 1.0) + std::fmod(s, 10.0) * 0.7 * along +
          1.2 * std::sin(1.3 * s) * across;
      gp->addSample(p, 0.0);
    }
    robot_at = p;
    RiskCostParameters r;
    r.alpha = kAlpha;
    risk = std::make_shared<const RiskCost>(gp, r);
    PlanCheckSettings c;
    c.alpha = kAlpha;
    check = std::make_shared<const PlanCheck>(world, robot, c, risk);
  }
};

void BM_FrontierTarget(benchmark::State& state) {
  const Problem problem(static_cast<int>(state.range(0)));
  CertifiedSetSettings settings;
  settings.resolution_m = 0.01 * static_cast<double>(state.range(1));  // range(1) in cm
  settings.margin = 1.46;
  FrontierTarget target;
  for (auto _ : state) {
    target = frontierTarget(*problem.world, *problem.risk, kAlpha, problem.robot_at,
                            Eigen::Vector2d(9.0, 9.0), settings);
    benchmark::DoNotOptimize(target.route.data());
  }
  state.counters["certified_m2"] = target.certified_area_m2;
  state.counters["cells"] = std::pow(10.0 / settings.resolution_m, 2);
}

void BM_CautiousDecision(benchmark::State& state) {
  const Problem problem(static_cast<int>(state.range(0)));
  CautiousPlannerSettings settings;
  settings.local.optimizer.num_intervals = 50;
  settings.local.optimizer.total_time_s = 12.0;
  settings.local.nominal_speed_mps = 0.5;
  settings.set.resolution_m = 0.1;
  settings.set.margin = 1.46;
  CautiousPlanner planner(problem.world, problem.robot, settings, problem.risk,
                          Eigen::Vector2d(9.0, 9.0), problem.check);
  const RobotState at_rest{0.0, problem.robot_at, Eigen::Vector2d::Zero()};
  const PlanAcceptor accept = [&](const std::vector<ReferenceSample>& plan) {
    return problem.check->check(plan, at_rest.t, at_rest.t + 0.24).accepted;
  };
  PlanUpdate update;
  for (auto _ : state) {
    update = planner.repair(at_rest, accept);
    benchmark::DoNotOptimize(update.plan.data());
  }
  state.counters["usable"] = update.plan_usable ? 1.0 : 0.0;
  state.counters["certified_m2"] = update.certified ? update.certified->area_m2 : 0.0;
}

BENCHMARK(BM_FrontierTarget)
    ->ArgNames({"n", "res_cm"})
    ->ArgsProduct({{100, 300, 1000}, {10, 25}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_CautiousDecision)
    ->ArgNames({"n"})
    ->Arg(100)
    ->Arg(300)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace riskplan
