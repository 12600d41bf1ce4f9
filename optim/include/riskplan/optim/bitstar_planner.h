#pragma once
// The paper's Algorithm 1: risk-aware BIT* (OMPL 1.5) with event-triggered replanning
// (docs/math.md#line-integral, #event-trigger), as an OnlinePlanner for the episode runner.
//
// Plan: BIT* in a RealVectorStateSpace(2) over the world bounds shrunk by the robot's bounding
// radius, minimising J = ∫ f ds (RiskLineIntegral) from the robot's position to the goal within
// a budget of T seconds and at most max_iterations BIT* iterations. States are valid when the
// SDF clearance exceeds the bounding radius + clearance_margin_m; edges are checked every
// motion_check_resolution_m. The returned path is BIT*'s own (no simplification: shortcutting
// by length would change J and could cut through the hazard it avoided), time-parameterised at
// constant speed into a dense reference (spacing reference_spacing_m, q = [x, y], q̇ = v·tangent,
// q̇ = 0 at the goal) and accepted only if the independent dense collision check passes.
//
// Online loop: the robot moves step_distance_m along the plan per move; after each move the
// trigger (ReplanTrigger, β′ = trigger_beta) checks the rest of the plan; if it fires, BIT* is
// cleared (planner clear, solution paths cleared, new start state) and solves again with the
// same budget. A failed or rejected replan keeps the old plan and says why in the note; the
// trigger then fires again at the next move, so the replan is retried.
//
// Reproducibility: with objective sampler kSeededEllipse (default) every BIT* solve draws its
// samples from an RNG seeded from (seed, number of solves so far), and nothing else in BIT*'s
// search is random, so with an iteration cap that binds before the time budget the same
// settings, GP and start give bit-identical paths in any process and in any order of planner
// creation. With a binding time budget the result depends on machine speed. (ompl::RNG::setSeed
// is never needed for this; with kOmplPathLengthDirect it would be, once, before any OMPL
// object is created.)
//
// Point robot only. Not thread-safe; one planner per thread.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/bitstar_trigger.h"
#include "riskplan/optim/risk_line_integral_objective.h"
#include "riskplan/optim/online_planner.h"

namespace riskplan {

enum class BitStarObjective {
  kRiskLineIntegral,  // J = ∫ f ds (the paper's)
  kPathLength,        // J = ∫ ds: the shortest-path baseline, same planner and sampler
};

// β′ = this · β when BitStarPlannerSettings::trigger_beta is 0 (and a scenario's default).
constexpr double kDefaultTriggerBetaFraction = 0.5;

struct BitStarPlannerSettings {
  double budget_s = 3.0;   // T per (re)plan, s (the paper's value)
  int max_iterations = 0;  // BIT* iterations per (re)plan; 0 = no cap
  BitStarObjective objective = BitStarObjective::kRiskLineIntegral;
  RiskLineIntegralSettings integral;
  RiskObjectiveOptions sampler;  // informed sampler kind and seed

  double speed_mps = 1.0;             // constant speed along the plan
  double step_distance_m = 0.25;      // distance moved between updates
  double reference_spacing_m = 0.05;  // spacing of the dense reference and trigger points
  double clearance_margin_m = 0.05;   // SDF clearance beyond the bounding radius
  double motion_check_resolution_m = 0.02;
  // β′ < β of the planner's RiskCost; 0 = kDefaultTriggerBetaFraction · β = β/2. Experiment 1 (12 seeds, 5000 iterations):
  // β′ = 0.01 let the robot reach true g up to 31.8 > α = 30 on 2 seeds, since under the
  // prior r_0.01 = 53 is far above the r_0.05 = 41 the plan was costed with; β′ = 0.025
  // kept every run below 27.3.
  double trigger_beta = 0.0;
  bool event_trigger = true;  // false: never replan after the first plan

  // BIT* parameters (OMPL defaults).
  unsigned int samples_per_batch = 100;
  bool use_k_nearest = true;
  double rewire_factor = 1.1;

  // Sets OMPL's process-wide log level to WARN (OMPL has no per-planner level) so replans do
  // not print BIT*'s INFO lines; false leaves the level alone.
  bool quiet_ompl = true;
};

// One BIT* solve.
struct BitStarSolution {
  bool solved = false;                // an exact solution (reaches the goal) was found
  std::vector<Eigen::Vector2d> path;  // vertices, start → goal
  double cost = std::numeric_limits<double>::infinity();  // J as BIT* summed it (Σ motionCost)
  double length_m = 0.0;
  int iterations = 0;  // BIT* iterations
  double planning_time_s = 0.0;
  std::uint64_t cost_evaluations = 0;  // evaluations of f during the solve
  // (time since the solve started, s; best cost) at every improvement, for anytime curves.
  std::vector<std::pair<double, double>> cost_history;
  std::string message;  // why there is no solution (empty when solved)
};

class BitStarPlanner : public OnlinePlanner {
 public:
  // risk: the cost whose GP handle the episode fills. Throws std::invalid_argument for a car
  // robot, a goal outside the shrunk bounds or without clearance, trigger_beta ≥ β, or a
  // non-positive budget, speed, step, spacing or resolution.
  BitStarPlanner(const World& world, const RobotModel& robot, RiskCost risk, Eigen::Vector2d goal,
                 BitStarPlannerSettings settings = {});
  ~BitStarPlanner() override;
  BitStarPlanner(const BitStarPlanner&) = delete;
  BitStarPlanner& operator=(const BitStarPlanner&) = delete;

  std::string name() const override { return "bitstar"; }
  PlanUpdate start(const RobotState& state) override;
  PlanUpdate update(const RobotState& state) override;
  // A new BIT* solve from state; accepted when accept passes (BIT* has one answer per solve).
  PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) override;
  // min(state.t + step_distance_m / speed_mps, end of the plan).
  double nextMoveEndTime(const RobotState& state) const override;

  // Clears BIT* and solves from `from` to the goal under the GP as it is now; does not touch
  // the online plan. Budget and iteration cap as in the settings unless given (> 0).
  BitStarSolution solve(const Eigen::Vector2d& from, double budget_s = 0.0, int max_iterations = 0);

  // The current dense plan and the trigger's snapshot of it.
  const std::vector<ReferenceSample>& plan() const { return plan_; }
  const std::vector<Eigen::Vector2d>& planPath() const { return plan_path_; }
  double planCost() const { return plan_cost_; }
  const ReplanTrigger& trigger() const { return trigger_; }
  const RiskLineIntegral& integral() const { return *integral_; }
  const BitStarPlannerSettings& settings() const { return settings_; }
  int numSolves() const { return num_solves_; }

  // Dense constant-speed reference along a polyline from time t0 (exposed for tests).
  static std::vector<ReferenceSample> timeParameterise(const std::vector<Eigen::Vector2d>& path,
                                                       double t0, double speed_mps,
                                                       double spacing_m);

 private:
  struct Ompl;  // BIT*, space information and problem definition (OMPL stays in the .cpp)

  // Solves from the state and, when the result passes the dense check, makes it the plan;
  // `what` ("first plan", "replan") prefixes the note.
  PlanUpdate replan(const RobotState& state, const char* what);

  World world_;
  RobotModel robot_;
  RiskCost risk_;
  Eigen::Vector2d goal_;
  BitStarPlannerSettings settings_;
  std::shared_ptr<RiskLineIntegral> integral_;
  ReplanTrigger trigger_;
  std::unique_ptr<Ompl> ompl_;

  std::vector<ReferenceSample> plan_;
  std::vector<Eigen::Vector2d> plan_path_;
  double plan_cost_ = std::numeric_limits<double>::infinity();
  bool plan_usable_ = false;
  int num_solves_ = 0;
};

}  // namespace riskplan
