#include "riskplan/optim/hybrid_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "riskplan/core/format.h"
#include "stopwatch.h"

namespace riskplan {

namespace {

// A grid search asks for f and r_β at the same cell centres more than once (the blocked test,
// the lazy cost, the smoothing's interpolation): one posterior evaluation per point.
struct PointKey {
  std::uint64_t x, y;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const { return k.x * 0x9E3779B97F4A7C15ull ^ k.y; }
};
PointKey keyOf(const Eigen::Vector2d& p) {
  PointKey k{};
  std::memcpy(&k.x, &p.x(), sizeof(double));
  std::memcpy(&k.y, &p.y(), sizeof(double));
  return k;
}

}  // namespace

HybridPlanner::HybridPlanner(std::shared_ptr<const World> world, RobotModel robot,
                             HybridPlannerSettings settings,
                             std::shared_ptr<const RiskCost> risk_cost, Eigen::VectorXd goal_q,
                             std::shared_ptr<const PlanCheck> check)
    : IncrementalGpmp2Planner(std::move(world), std::move(robot), settings.local, risk_cost,
                              std::move(goal_q)),
      hybrid_(std::move(settings)),
      planning_risk_(std::move(risk_cost)),
      check_(std::move(check)) {
  if (!planning_risk_) throw std::invalid_argument("HybridPlanner: the risk cost is null");
  if (!check_) throw std::invalid_argument("HybridPlanner: the plan check is null");
  if (!(hybrid_.switch_ratio > 0.0 && hybrid_.switch_ratio <= 1.0)) {
    throw std::invalid_argument("HybridPlanner: switch_ratio must be in (0, 1], got " +
                                formatNumber(hybrid_.switch_ratio));
  }
  if (!(hybrid_.cost_spacing_m > 0.0)) {
    throw std::invalid_argument("HybridPlanner: cost_spacing_m must be positive");
  }
  if (hybrid_.period_steps < 0) throw std::invalid_argument("HybridPlanner: period_steps < 0");
}

HybridPlanner::PlanScan HybridPlanner::scanPlan(const std::vector<ReferenceSample>& plan,
                                                double t) const {
  PlanScan scan;
  const RiskCost& risk = *planning_risk_;
  bool have_previous = false;
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  double f_previous = 1.0;
  double arc_since = 0.0;  // arc length since the last evaluated point
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (plan[i].t + 1e-9 < t) continue;
    const Eigen::Vector2d p = plan[i].q.head<2>();
    if (have_previous) arc_since += (p - previous).norm();
    previous = p;
    const bool last = i + 1 == plan.size();
    if (have_previous && arc_since < hybrid_.cost_spacing_m && !last) continue;
    const RiskCostValue v = risk.evaluate(p, false);
    scan.max_risk = std::max(scan.max_risk, v.risk);
    if (have_previous) scan.cost += 0.5 * arc_since * (f_previous + v.cost);
    f_previous = v.cost;
    arc_since = 0.0;
    have_previous = true;
  }
  return scan;
}

double HybridPlanner::lineCost(const std::vector<ReferenceSample>& plan, double t) const {
  return scanPlan(plan, t).cost;
}

bool HybridPlanner::passesCheck(const std::vector<ReferenceSample>& plan, double t_now) const {
  if (plan.empty()) return false;
  const double decision = std::min(t_now + intervalDuration(), plan.back().t);
  return check_->check(plan, t_now, decision).accepted;
}

GlobalSearchRecord HybridPlanner::searchCandidates(const RobotState& state,
                                                   const std::string& trigger,
                                                   const PlanAcceptor& passes) {
  const auto started = std::chrono::steady_clock::now();
  GlobalSearchRecord record;
  record.trigger = trigger;
  candidates_.clear();
  holes_.clear();
  search_iterations_ = 0;

  GlobalSearchSettings search = hybrid_.search;
  search.clearance_m =
      std::max(search.clearance_m, optimizer_.robot().boundingRadius() + 0.5 * search.resolution_m);
  const RiskCost& risk = *planning_risk_;
  std::unordered_map<PointKey, RiskCostValue, PointKeyHash> memo;
  const auto value = [&risk, &memo](const Eigen::Vector2d& x) -> const RiskCostValue& {
    const PointKey key = keyOf(x);
    auto found = memo.find(key);
    if (found == memo.end()) found = memo.emplace(key, risk.evaluate(x, false)).first;
    return found->second;
  };
  // Blocked: cells within risk_clearance_m of a cell centre where r_β > α_plan (a box of
  // ±k cells, k = round(clearance / resolution)); neighbours are cell centres too, so the memo
  // keeps it at one posterior evaluation per cell.
  const double blocked_above = risk.parameters().alpha;
  const int k = static_cast<int>(std::lround(hybrid_.risk_clearance_m / search.resolution_m));
  const double h = search.resolution_m;
  const auto blocked = [&value, blocked_above, k, h](const Eigen::Vector2d& x) {
    for (int i = -k; i <= k; ++i) {
      for (int j = -k; j <= k; ++j) {
        if (value(x + h * Eigen::Vector2d(i, j)).risk > blocked_above) return true;
      }
    }
    return false;
  };
  const GlobalSearchResult found = globalSearch(
      optimizer_.world(), [&value](const Eigen::Vector2d& x) { return value(x).cost; },
      state.q.head<2>(), goal_q_.head<2>(), search, blocked);
  if (!found.ok()) {
    record.outcome = "global search: no path (" + found.message + ")";
    record.time_s = secondsSince(started);
    return record;
  }
  holes_ = found.holes;
  for (const GlobalPath& path : found.paths) {
    if (!(path.length_m > 0.0)) continue;
    Trajectory initial;
    try {
      initial = alongPath(state, path, goal_q_);
    } catch (const std::invalid_argument&) {
      continue;  // a path whose ends do not match the state (snapped off the grid)
    }
    Candidate c;
    c.result = optimizer_.optimize(initial, 1);
    c.signature = path.signature;
    search_iterations_ += c.result.solver.iterations;
    ++record.candidates;
    if (c.result.solver.solution_usable) {
      const std::vector<ReferenceSample> plan = referenceOf(c.result.trajectory, 0, state.t);
      c.passed = passes(plan);
      c.cost = lineCost(plan, state.t);
    }
    if (!c.passed) {
      // The optimiser's risk term is soft (a residual above α_plan, not a bound) and can pull
      // the path back onto the α contour; the seed itself kept risk_clearance_m from it.
      const std::vector<ReferenceSample> seed = referenceOf(initial, 0, state.t);
      if (passes(seed)) {
        c.result.trajectory = initial;
        c.result.solver.solution_usable = true;
        c.passed = true;
        c.seed = true;
        c.cost = lineCost(seed, state.t);
      }
    }
    record.passed += c.passed ? 1 : 0;
    candidates_.push_back(std::move(c));
  }
  record.outcome = std::to_string(record.passed) + " of " + std::to_string(record.candidates) +
                   " candidates passed the plan check";
  if (found.budget_exhausted) record.outcome += " (the search's time budget ran out)";
  record.time_s = secondsSince(started);
  return record;
}

std::vector<int> HybridPlanner::planSignature(const RobotState& state) const {
  if (holes_.empty() || plan_.numStates() == 0) return {};
  std::vector<Eigen::Vector2d> polyline{state.q.head<2>()};
  for (int i = current_ + 1; i <= plan_.numIntervals(); ++i) polyline.push_back(plan_.q(i).head<2>());
  polyline.push_back(goal_q_.head<2>());
  return homotopySignature(polyline, holes_);
}

int HybridPlanner::bestCandidate(const std::vector<int>& current_class) const {
  int best = -1;
  int same = -1;  // the cheapest passing candidate in the current plan's class
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    if (!candidates_[c].passed) continue;
    const double cost = candidates_[c].cost;
    if (best < 0 || cost < candidates_[static_cast<std::size_t>(best)].cost) best = static_cast<int>(c);
    if (!current_class.empty() && candidates_[c].signature == current_class &&
        (same < 0 || cost < candidates_[static_cast<std::size_t>(same)].cost)) {
      same = static_cast<int>(c);
    }
  }
  // Hysteresis between classes: the plan changes side only for a clear gain, so symmetric
  // routes (two equal loops) do not alternate as the belief moves.
  if (same >= 0 && best != same &&
      !(candidates_[static_cast<std::size_t>(best)].cost <
        hybrid_.switch_ratio * candidates_[static_cast<std::size_t>(same)].cost)) {
    return same;
  }
  return best;
}

PlanUpdate HybridPlanner::adoptCandidate(const RobotState& state, int c, GlobalSearchRecord record,
                                         const std::string& note) {
  adopt(state, candidates_[static_cast<std::size_t>(c)].result);
  PlanUpdate update;
  update.replanned = true;
  update.plan_usable = true;
  update.plan = reference();
  update.note = note;
  update.solver_iterations = search_iterations_;
  record.winner = c + 1;
  update.global_search = std::move(record);
  return update;
}

PlanUpdate HybridPlanner::chooseAgainstLocal(const RobotState& state, PlanUpdate local,
                                             const std::string& trigger, bool local_passes,
                                             double local_cost) {
  // The local plan is the planner's plan now; the search must not disturb it if it is kept.
  const Trajectory local_plan = plan_;
  const OptimizationResult local_result = last_result_;
  const int local_current = current_;
  const double local_start = start_time_;
  GlobalSearchRecord record = searchCandidates(
      state, trigger, [this, &state](const std::vector<ReferenceSample>& plan) {
        return passesCheck(plan, state.t);
      });
  const int best = bestCandidate(planSignature(state));
  if (best >= 0) {
    const double best_cost = candidates_[static_cast<std::size_t>(best)].cost;
    if (!local_passes || best_cost < hybrid_.switch_ratio * local_cost) {
      const std::string why =
          local_passes ? "J " + formatSignificant(best_cost, 4) + " against the local plan's " +
                             formatSignificant(local_cost, 4)
                       : "the local plan does not pass the plan check";
      PlanUpdate chosen = adoptCandidate(
          state, best, record,
          "global search (" + trigger + "): candidate " + std::to_string(best + 1) + " of " +
              std::to_string(record.candidates) + " adopted, " + why);
      chosen.global_search->outcome += "; candidate " + std::to_string(best + 1) + " adopted, " + why;
      chosen.planning_time_s = local.planning_time_s + record.time_s;
      chosen.solver_iterations += local.solver_iterations;
      return chosen;
    }
    record.outcome += "; the local plan kept (J " + formatSignificant(local_cost, 4) +
                      ", best candidate " + formatSignificant(best_cost, 4) + ")";
  } else {
    record.outcome += local_passes ? "; the local plan kept" : "; nothing passes";
  }
  plan_ = local_plan;
  last_result_ = local_result;
  current_ = local_current;
  start_time_ = local_start;
  local.planning_time_s += record.time_s;
  local.solver_iterations += search_iterations_;
  local.global_search = std::move(record);
  return local;
}

void HybridPlanner::rememberRisk(const std::vector<ReferenceSample>& plan, double t) {
  const PlanScan scan = scanPlan(plan, t);
  last_margin_ = check_->settings().alpha - scan.max_risk;
  last_crossed_ = scan.max_risk > planning_risk_->parameters().alpha;
}

PlanUpdate HybridPlanner::start(const RobotState& state) {
  steps_ = 0;
  PlanUpdate local = IncrementalGpmp2Planner::start(state);
  const bool local_passes = local.plan_usable && passesCheck(local.plan, state.t);
  const double local_cost =
      local_passes ? lineCost(local.plan, state.t) : std::numeric_limits<double>::infinity();
  PlanUpdate chosen =
      chooseAgainstLocal(state, std::move(local), "start", local_passes, local_cost);
  if (!chosen.plan.empty()) rememberRisk(chosen.plan, state.t);
  return chosen;
}

PlanUpdate HybridPlanner::update(const RobotState& state) {
  PlanUpdate local = IncrementalGpmp2Planner::update(state);
  ++steps_;
  if (!local.replanned || local.plan.empty()) return local;
  // A local replan the check refuses goes to repair(), which searches ("rejected").
  if (!local.plan_usable || !passesCheck(local.plan, state.t)) return local;
  const PlanScan scan = scanPlan(local.plan, state.t);
  const double margin = check_->settings().alpha - scan.max_risk;
  const bool crossed = scan.max_risk > planning_risk_->parameters().alpha;
  std::string trigger;
  if (crossed && !last_crossed_) {
    trigger = "crossing";
  } else if (hybrid_.margin_threshold > 0.0 && margin < hybrid_.margin_threshold &&
             last_margin_ >= hybrid_.margin_threshold) {
    trigger = "margin";
  } else if (hybrid_.period_steps > 0 && steps_ % hybrid_.period_steps == 0) {
    trigger = "period";
  }
  last_margin_ = margin;
  last_crossed_ = crossed;
  if (trigger.empty()) return local;
  // The local plan passed the check above, and its J is the scan's.
  PlanUpdate chosen = chooseAgainstLocal(state, std::move(local), trigger, true, scan.cost);
  rememberRisk(chosen.plan, state.t);
  return chosen;
}

PlanUpdate HybridPlanner::repair(const RobotState& state, const PlanAcceptor& accept) {
  GlobalSearchRecord record = searchCandidates(state, "rejected", accept);
  const int best = bestCandidate(planSignature(state));
  if (best >= 0) {
    PlanUpdate repaired = adoptCandidate(
        state, best, record,
        "repaired from the global search: candidate " + std::to_string(best + 1) + " of " +
            std::to_string(record.candidates));
    repaired.global_search->outcome += "; candidate " + std::to_string(best + 1) + " adopted";
    repaired.planning_time_s = record.time_s;
    rememberRisk(repaired.plan, state.t);
    return repaired;
  }
  const int iterations = search_iterations_;
  PlanUpdate repaired = IncrementalGpmp2Planner::repair(state, accept);
  record.outcome += repaired.plan_usable ? "; an iGPMP2 repair adopted" : "; no repair passed";
  repaired.planning_time_s += record.time_s;
  repaired.solver_iterations += iterations;
  repaired.global_search = std::move(record);
  if (repaired.plan_usable && !repaired.plan.empty()) rememberRisk(repaired.plan, state.t);
  return repaired;
}

}  // namespace riskplan
