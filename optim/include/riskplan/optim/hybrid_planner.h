#pragma once
// The hybrid planner (docs/math.md#hybrid-planner): risk-aware iGPMP2 for the per-step warm
// replan, plus a global search on the current belief whose best paths in distinct homotopy
// classes seed fresh iGPMP2 solves, so the plan can switch to the other side of an obstacle or
// of a hazard region once the belief shows it — which a local optimiser warm-started from its
// last plan cannot.
//
// When the search runs (each is an event; GlobalSearchRecord::trigger names it):
//   start     the first plan;
//   rejected  the supervisor refused the local replan and asks for a repair (repair());
//   margin    α − max r_β along the remaining local plan fell below margin_threshold
//             (it was at or above it at the previous step);
//   crossing  a region with r_β > α_plan newly crosses the remaining plan;
//   period    every period_steps steps (0 = never).
// The search: globalSearch (global_search.h) from the robot to the goal over f, the planning
// risk cost (knee α_plan), with the cells where r_β > α blocked, so that every region above α
// is a hole and the classes around it on either side are distinct candidates; each candidate
// path becomes an initial trajectory at the nominal speed (initialTrajectoryFromPath) and is
// optimised by the same iGPMP2 optimiser with the robot's state held.
// The criterion: of the optimised candidates that pass the plan check, the one with the least
// J = ∫ f ds along its plan (f ≡ 1 under α_plan, so between plans under α_plan: the shortest)
// wins. At a margin, crossing or period event it replaces the local replan only if that failed
// the check or costs more than J_candidate / switch_ratio (hysteresis: no flip-flopping between
// classes of nearly equal cost). At start it replaces the local plan under the same rule; in
// repair() the best passing candidate is adopted, else the iGPMP2 repairs are tried.
//
// Determinism: the search's time budget is a safety net; when it runs out the result depends on
// the machine's speed, and GlobalSearchRecord::outcome says so. Not thread-safe.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "riskplan/optim/global_search.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/optim/plan_check.h"

namespace riskplan {

// The defaults, also those of a scenario's planner.hybrid section.
struct HybridDefaults {
  static constexpr double kResolutionM = 0.2;
  static constexpr int kCandidates = 3;
  static constexpr double kTimeBudgetS = 2.0;  // the search alone; a safety net (see the header)
  static constexpr double kMarginThreshold = 0.0;
  static constexpr int kPeriodSteps = 0;
  static constexpr double kSwitchRatio = 0.9;
  static constexpr double kRiskClearanceM = 0.2;
};

struct HybridPlannerSettings {
  IncrementalPlannerSettings local;
  // resolution, clearance (raised to the robot's radius + half a cell), classes, budget.
  GlobalSearchSettings search{HybridDefaults::kResolutionM, 0.3, HybridDefaults::kCandidates,
                              HybridDefaults::kTimeBudgetS};
  double margin_threshold = HybridDefaults::kMarginThreshold;  // hazard units; ≤ 0: no margin event
  int period_steps = HybridDefaults::kPeriodSteps;             // 0: no periodic search
  // A candidate replaces a passing local plan when J_c < switch_ratio·J_l.
  double switch_ratio = HybridDefaults::kSwitchRatio;
  double cost_spacing_m = 0.2;    // spacing of the f samples of J along a plan
  // The search keeps this far from cells where r_β > α_plan (m; rounded to whole cells).
  double risk_clearance_m = HybridDefaults::kRiskClearanceM;
};

class HybridPlanner : public IncrementalGpmp2Planner {
 public:
  // risk_cost: the planning risk cost (knee α_plan), not null. check: the supervisor's plan
  // check (its α is the bound regions are blocked above), not null. Throws
  // std::invalid_argument for null arguments, switch_ratio outside (0, 1], cost_spacing_m ≤ 0,
  // period_steps < 0, and what IncrementalGpmp2Planner and globalSearch reject.
  HybridPlanner(std::shared_ptr<const World> world, RobotModel robot,
                HybridPlannerSettings settings, std::shared_ptr<const RiskCost> risk_cost,
                Eigen::VectorXd goal_q, std::shared_ptr<const PlanCheck> check);

  std::string name() const override { return "hybrid"; }
  PlanUpdate start(const RobotState& state) override;
  PlanUpdate update(const RobotState& state) override;
  PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) override;

  // The candidates of the last global search, optimised (cheapest class first), with their
  // classes' signatures against that search's holes; for tests and figures.
  struct Candidate {
    OptimizationResult result;  // the optimised plan (result.trajectory), times from the state
    std::vector<int> signature;
    bool passed = false;    // the plan check's verdict (or the supervisor's, in repair())
    bool seed = false;      // the optimised plan failed, the seed (the path at the nominal speed) passed
    double cost = 0.0;      // J = ∫ f ds along the plan
  };
  const std::vector<Candidate>& lastCandidates() const { return candidates_; }
  const std::vector<HomotopyHole>& lastHoles() const { return holes_; }

  // J = ∫ f ds along the plan from time t on, f the planning risk cost sampled every
  // cost_spacing_m of arc length (trapezoid rule).
  double lineCost(const std::vector<ReferenceSample>& plan, double t) const;

 private:
  struct PlanScan {
    double cost = 0.0;  // J
    double max_risk = -std::numeric_limits<double>::infinity();  // max r_β at the samples
  };
  PlanScan scanPlan(const std::vector<ReferenceSample>& plan, double t) const;
  // Records the margin and crossing state of the plan now followed, for the next events.
  void rememberRisk(const std::vector<ReferenceSample>& plan, double t);
  // Runs the search from state and optimises its candidates; fills candidates_ and holes_.
  // passes judges a candidate's reference (the plan check, or the supervisor's acceptor).
  GlobalSearchRecord searchCandidates(const RobotState& state, const std::string& trigger,
                                      const PlanAcceptor& passes);
  // The cheapest candidate that passed (index into candidates_), or -1; a candidate in
  // current_class (the plan's signature) is kept unless another costs < switch_ratio × it.
  int bestCandidate(const std::vector<int>& current_class) const;
  // The signature of the plan followed now (robot → remaining support states → goal) against
  // the last search's holes; empty without either.
  std::vector<int> planSignature(const RobotState& state) const;
  // Adopts candidate c as the plan from state; returns the update proposing it.
  PlanUpdate adoptCandidate(const RobotState& state, int c, GlobalSearchRecord record,
                            const std::string& note);
  // At a start or event: keep `local` or switch to the best candidate (see the header).
  // local_passes and local_cost (J, +∞ when it does not pass) are the caller's verdict on it.
  PlanUpdate chooseAgainstLocal(const RobotState& state, PlanUpdate local,
                                const std::string& trigger, bool local_passes, double local_cost);
  bool passesCheck(const std::vector<ReferenceSample>& plan, double t_now) const;

  HybridPlannerSettings hybrid_;
  std::shared_ptr<const RiskCost> planning_risk_;
  std::shared_ptr<const PlanCheck> check_;
  std::vector<Candidate> candidates_;
  std::vector<HomotopyHole> holes_;
  int steps_ = 0;                  // update() calls since the start
  double last_margin_ = 0.0;       // α − max r_β of the remaining plan at the previous step
  bool last_crossed_ = false;      // whether max r_β > α_plan there
  int search_iterations_ = 0;      // solver iterations of the last search's candidates
};

}  // namespace riskplan
