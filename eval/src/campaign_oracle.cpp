// The campaign's oracle: a plan made once knowing the true hazard (campaign.h, runOracleEpisode).
//
// Decisions:
// - The truth enters the optimiser as a GP of noise-free readings (truthGp), so the oracle is
//   the same iGPMP2 optimisation, factors and settings as the planners it is compared with;
//   only its knowledge differs.
// - Local optimisation alone is a poor oracle: from the straight line, a risk term of
//   exp(γ(g − α)) with g ≈ 100 ≫ α dwarfs the obstacle term and Levenberg–Marquardt wanders
//   (measured on car_small: colliding 20 m paths). A grid search on the truth first finds the
//   way around — the hybrid planner's global search, on length·(1 + 1000·max(0, g − α′)/α′),
//   α′ the oracle's threshold, one path per homotopy class — and the optimiser starts from
//   those paths, where the risk term is already inactive.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>

#include "riskplan/optim/global_search.h"
#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/eval/campaign.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

// Weight of hazard above α′ in the grid search, per unit of relative excess: 1 m driven at
// 10 % above α′ costs as much as a 100 m detour, so the search exceeds α′ only when it must.
constexpr double kExcessPenalty = 1000.0;
// Homotopy classes the oracle optimises from, and the search's wall-clock safety net
// (bench_global_search: 2.7 ms for 1 class, 4.6 ms for 4, at 0.1 m on a 10 m × 10 m world).
constexpr int kOracleCandidates = 3;
constexpr double kOracleSearchBudgetS = 10.0;

struct TruthSamples {
  GpHyperparameters hyperparameters;
  std::vector<Eigen::Vector2d> positions;
  std::vector<double> values;
};

TruthSamples truthSamples(const HazardField& hazard, const WorldBounds& bounds,
                          const OracleSettings& settings) {
  TruthSamples truth;
  const std::vector<HazardSource>& sources = hazard.sources();
  const std::optional<PriorSampleHazard>& field = hazard.priorSample();
  if (sources.empty() && !field) return truth;
  double min_width = std::numeric_limits<double>::infinity();
  double max_gain = 0.0;
  for (const HazardSource& s : sources) {
    min_width = std::min({min_width, s.width_x, s.width_y});
    max_gain = std::max(max_gain, s.gain);
  }
  if (field) {  // a prior sample varies on the scale ℓ everywhere: the lattice covers the world
    min_width = std::min(min_width, std::sqrt(2.0) * field->length_scale);
    max_gain = std::max(max_gain, 3.0 * std::sqrt(field->signal_variance));
  }
  GpHyperparameters& h = truth.hyperparameters;
  h.length_scale = min_width / std::sqrt(2.0);
  h.signal_variance = std::max(max_gain * max_gain, 1.0);
  h.noise_variance = settings.noise_ratio * h.signal_variance;
  const double spacing = settings.spacing * h.length_scale;
  const Eigen::Vector2d extent = bounds.max - bounds.min;
  const int nx = static_cast<int>(std::floor(extent.x() / spacing + 1e-9)) + 1;
  const int ny = static_cast<int>(std::floor(extent.y() / spacing + 1e-9)) + 1;
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const Eigen::Vector2d p = bounds.min + spacing * Eigen::Vector2d(ix, iy);
      bool near = field.has_value();
      for (const HazardSource& s : sources) {
        const Eigen::Vector2d d = (p - s.peak()).cwiseAbs();
        if (d.x() <= settings.margin * s.width_x && d.y() <= settings.margin * s.width_y) {
          near = true;
          break;
        }
      }
      if (!near) continue;
      truth.positions.push_back(p);
      truth.values.push_back(hazard.value(p));
    }
  }
  return truth;
}

// Clearance of the bounding disc at p: to obstacles and to the world's edges, m.
double discClearance(const World& world, double radius, const Eigen::Vector2d& p) {
  const WorldBounds& b = world.bounds;
  const double edge =
      std::min({p.x() - b.min.x(), b.max.x() - p.x(), p.y() - b.min.y(), b.max.y() - p.y()});
  return std::min(world.sdf.distance(p), edge) - radius;
}

// The oracle's routes: the hybrid planner's global search (optim/global_search.h) on the truth,
// minimising ∫ (1 + 1000·max(0, g − α′)/α′) ds among cells whose bounding disc keeps
// margin_m of clearance (less where the start or goal itself is closer), the best path in
// each of up to max_candidates homotopy classes.
GlobalSearchResult truthRoutes(const World& world, const RobotModel& robot,
                               const HazardField& hazard, double alpha, double resolution_m,
                               double margin_m, const Eigen::Vector2d& start,
                               const Eigen::Vector2d& goal) {
  const double radius = robot.boundingRadius();
  const double margin = std::max(0.0, std::min({margin_m, discClearance(world, radius, start),
                                                discClearance(world, radius, goal)}));
  GlobalSearchSettings search;
  search.resolution_m = resolution_m;
  search.clearance_m = radius + margin;
  search.max_candidates = kOracleCandidates;
  search.time_budget_s = kOracleSearchBudgetS;
  const double threshold = std::max(alpha, 1e-9);
  return globalSearch(
      world,
      [&hazard, alpha, threshold](const Eigen::Vector2d& p) {
        return 1.0 + kExcessPenalty * std::max(0.0, hazard.value(p) - alpha) / threshold;
      },
      start, goal, search);
}

// The oracle's one plan (see runOracleEpisode), then no replanning: after every move the same
// plan is handed back, and moves end at the plan's support times as iGPMP2's do.
class OraclePlanner : public OnlinePlanner {
 public:
  OraclePlanner(std::shared_ptr<const World> world, RobotModel robot, OptimizerSettings settings,
                std::shared_ptr<const RiskCost> truth, HazardField hazard, Eigen::VectorXd goal_q,
                double alpha, double grid_resolution_m)
      : optimizer_(world, robot, settings, nullptr),
        world_(std::move(world)),
        robot_(std::move(robot)),
        truth_(std::move(truth)),
        hazard_(std::move(hazard)),
        goal_q_(std::move(goal_q)),
        alpha_(alpha),
        grid_resolution_m_(grid_resolution_m) {}

  std::string name() const override { return "oracle"; }

  PlanUpdate start(const RobotState& state) override {
    const auto started = std::chrono::steady_clock::now();
    start_time_ = state.t;
    const OptimizerSettings& settings = optimizer_.settings();
    Eigen::VectorXd x0(2 * state.q.size());
    x0 << state.q, state.q_dot;

    std::vector<Trajectory> initial;
    // 1. The global search's paths on the truth, one per homotopy class, at the scenario's
    // pace (its duration over each path).
    const GlobalSearchResult routes =
        truthRoutes(*world_, robot_, hazard_, truth_->parameters().alpha, grid_resolution_m_,
                    settings.obstacle_epsilon_m, state.q.head<2>(), goal_q_.head<2>());
    for (const GlobalPath& path : routes.paths) {
      if (!(path.length_m > 0.0)) continue;
      try {
        initial.push_back(initialTrajectoryFromPath(path, state.q, goal_q_, settings.num_intervals,
                                                    path.length_m / settings.total_time_s));
      } catch (const std::invalid_argument&) {
        // A path whose ends do not match (snapped off the grid): the straight line remains.
      }
    }
    // 2. The straight line, as iGPMP2 starts (obstacles first, see below).
    initial.push_back(straightLineTrajectory(state.q, goal_q_, settings.num_intervals,
                                             settings.total_time_s, settings.tie_break_offset_m));

    std::optional<Candidate> best;
    for (std::size_t k = 0; k < initial.size(); ++k) {
      Trajectory start_path = initial[k];
      start_path.setState(0, x0);
      const bool straight = k + 1 == initial.size();
      if (straight) {
        // Obstacles and smoothness first, then the truth's risk from there: the risk term
        // alone can pull the line through an obstacle before the obstacle term bends it.
        optimizer_.setRiskCost(nullptr);
        start_path = optimizer_.optimize(start_path, 1).trajectory;
      }
      optimizer_.setRiskCost(truth_);
      const OptimizationResult result = optimizer_.optimize(start_path, 1);
      Candidate c = judge(result);
      if (!best || better(c, *best)) best = std::move(c);
    }

    first_.replanned = true;
    first_.plan_usable = best->usable;
    if (!best->usable) first_.note = "oracle: no collision-free plan among the candidates";
    const Trajectory dense = densify(best->trajectory, kReferencePointsPerInterval);
    for (int i = 0; i < dense.numStates(); ++i) {
      first_.plan.push_back({start_time_ + dense.time(i), dense.q(i), dense.qdot(i)});
    }
    dt_s_ = best->trajectory.dt();
    first_.planning_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return first_;
  }

  PlanUpdate update(const RobotState& /*state*/) override {
    PlanUpdate kept;
    kept.replanned = false;
    kept.plan_usable = first_.plan_usable;
    kept.plan = first_.plan;
    return kept;
  }

  // The oracle plans on the truth; a repair is a new plan on the truth from where it is.
  PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) override {
    const PlanUpdate previous = first_;
    const double previous_start = start_time_;
    const double previous_dt = dt_s_;
    first_ = PlanUpdate{};
    PlanUpdate fresh = start(state);
    if (fresh.plan_usable && accept(fresh.plan)) {
      fresh.note = "repaired (a new plan on the truth)";
      return fresh;
    }
    first_ = previous;
    start_time_ = previous_start;
    dt_s_ = previous_dt;
    fresh.plan_usable = false;
    fresh.note = "repair failed: the new plan on the truth does not pass the plan check";
    return fresh;
  }

  double nextMoveEndTime(const RobotState& state) const override {
    const double k = std::floor((state.t - start_time_) / dt_s_ + 1e-6);
    return start_time_ + (k + 1.0) * dt_s_;
  }

 private:
  static constexpr int kReferencePointsPerInterval = 20;  // as IncrementalPlannerSettings
  static constexpr int kCheckPointsPerInterval = 10;

  struct Candidate {
    Trajectory trajectory;
    bool usable = false;
    double max_hazard = std::numeric_limits<double>::infinity();
    double length_m = std::numeric_limits<double>::infinity();
  };

  Candidate judge(const OptimizationResult& result) const {
    Candidate c;
    c.trajectory = result.trajectory;
    const DenseCheck report = optimizer_.evaluatePlan(c.trajectory);
    c.usable = result.solver.solution_usable && report.collision_free && report.inside_bounds;
    c.length_m = report.path_length_m;
    c.max_hazard = 0.0;
    const Trajectory dense = densify(c.trajectory, kCheckPointsPerInterval);
    for (int i = 0; i < dense.numStates(); ++i) {
      c.max_hazard = std::max(c.max_hazard, hazard_.value(dense.q(i).head<2>()));
    }
    return c;
  }

  // Collision-free first; then within α; then the shorter (or, both above α, the less exposed).
  bool better(const Candidate& a, const Candidate& b) const {
    if (a.usable != b.usable) return a.usable;
    const bool a_safe = a.max_hazard <= alpha_, b_safe = b.max_hazard <= alpha_;
    if (a_safe != b_safe) return a_safe;
    if (a_safe) return a.length_m < b.length_m;
    return a.max_hazard < b.max_hazard;
  }

  TrajectoryOptimizer optimizer_;
  std::shared_ptr<const World> world_;
  RobotModel robot_;
  std::shared_ptr<const RiskCost> truth_;
  HazardField hazard_;
  Eigen::VectorXd goal_q_;
  double alpha_;
  double grid_resolution_m_;
  double start_time_ = 0.0;
  double dt_s_ = 1.0;
  PlanUpdate first_;
};

}  // namespace

std::shared_ptr<GaussianProcess> truthGp(const HazardField& hazard, const WorldBounds& bounds,
                                         const OracleSettings& settings) {
  const TruthSamples truth = truthSamples(hazard, bounds, settings);
  auto gp = std::make_shared<GaussianProcess>(truth.hyperparameters);
  for (std::size_t i = 0; i < truth.positions.size(); ++i) {
    gp->addSample(truth.positions[i], truth.values[i]);
  }
  return gp;
}

EpisodeResult runOracleEpisode(const Scenario& scenario, const OracleSettings& settings) {
  const auto world = std::make_shared<const World>(buildWorld(scenario));
  const RobotModel robot = buildRobot(scenario);
  const HazardField hazard(scenario.hazard_sources, scenario.hazard_prior_sample);
  RiskCostParameters truth_cost = scenario.risk.cost;
  truth_cost.metric = RiskMetricKind::kExpectation;
  truth_cost.alpha = scenario.risk.cost.alpha * (1.0 - settings.alpha_margin);
  truth_cost.gradient_form = RiskGradientForm::kExact;
  const auto truth =
      std::make_shared<const RiskCost>(truthGp(hazard, world->bounds, settings), truth_cost);

  // The run itself is the scenario runner's loop with this planner; its readings go to the
  // runner's GP, which only the per-step records read.
  ScenarioOverrides built;
  built.world = world;
  ScenarioSetup setup = setupScenario(scenario, built);
  EpisodeSettings episode = setup.episode;
  episode.gp_fit_period = 0;
  OraclePlanner planner(world, robot, optimizerSettings(scenario, robot.configurationDim()), truth,
                        hazard, toConfiguration(scenario.goal, robot.type()),
                        scenario.risk.cost.alpha, settings.grid_resolution_m);
  // The supervisor judges the oracle's plan on the truth it planned on (r = E[g] of the truth
  // GP, bounded by α), with the same collision and kinematic tests as every planner.
  RiskCostParameters truth_check = truth_cost;
  truth_check.alpha = scenario.risk.cost.alpha;
  PlanCheckSettings check_settings = planCheckSettings(scenario);
  check_settings.extrapolate_slope = false;  // the truth needs no forecast
  check_settings.stop_evidence = 0.0;        // and vouches for every stopping point
  const PlanCheck check(world, robot, check_settings,
                        std::make_shared<const RiskCost>(truth->gpHandle(), truth_check));
  return runEpisode(*setup.world, setup.robot, setup.hazard, setup.start, episode, setup.gp,
                    *setup.risk, scenario.risk.cost.alpha, planner, check);
}

}  // namespace riskplan
