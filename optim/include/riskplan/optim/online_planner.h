#pragma once
// What the closed loop needs from a planner: a first plan, and after every move (once the
// move's hazard samples are in the GP) a decision to keep or replace the plan; plus the
// time-stamped plan and state types both sides speak. The episode loop and the safety
// supervisor (riskplan/sim) drive planners through this interface only.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace riskplan {

// One time-stamped point of a reference trajectory: configuration q (length d) and its
// world-frame velocity q̇ (length d).
struct ReferenceSample {
  double t = 0.0;  // s
  Eigen::VectorXd q;
  Eigen::VectorXd q_dot;
};

// q̇ for the car is [v cos θ, v sin θ, ω], the same world-frame velocity the planner's state
// uses, so an executed state can be written back into the trajectory as a held state.
struct RobotState {
  double t = 0.0;  // s
  Eigen::VectorXd q;
  Eigen::VectorXd q_dot;
};

// Reference at time t by linear interpolation of a dense, time-ordered reference; clamps to the
// ends outside [t_front, t_back]. Throws std::invalid_argument for an empty reference.
ReferenceSample sampleReference(const std::vector<ReferenceSample>& reference, double t);

// A global search on the belief made at a step (HybridPlanner): why, how long, what it found.
struct GlobalSearchRecord {
  std::string trigger;     // "start", "rejected", "margin", "crossing" or "period"
  double time_s = 0.0;     // the search and the candidates' optimisations, wall clock
  int candidates = 0;      // homotopy classes found and optimised
  int passed = 0;          // candidates that passed the plan check
  int winner = 0;          // 1-based index of the adopted candidate (cheapest class first); 0: none
  std::string outcome;     // one line: what was adopted and why, or why nothing was
};

// Cautious mode's certified set at a step (CautiousPlanner, docs/math.md#cautious-mode).
struct CertifiedSetRecord {
  double area_m2 = 0.0;            // cells with r_β ≤ α − δ
  double reachable_area_m2 = 0.0;  // of those, connected to the robot
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // the frontier point planned to
  double target_cost_to_go_m = 0.0;  // its route length to the goal through unexplored space
  std::string kind;                  // "goal", "frontier" or "no_progress"
};

struct PlanUpdate {
  bool replanned = false;     // a new plan was computed at this call
  bool plan_usable = true;    // the planner's own verdict on the plan it holds now
  std::string note;           // why a replan was rejected or failed (empty when fine)
  double planning_time_s = 0.0;
  int solver_iterations = 0;
  // The plan now proposed, dense and time-stamped, starting at or before the robot's time and
  // ending at the goal. The safety supervisor decides whether it is executed.
  std::vector<ReferenceSample> plan;
  // A planner that replans on events (BIT*, docs/math.md#event-trigger): the point whose risk
  // made it replan at this call. Planners that replan at every step leave it empty.
  std::optional<Eigen::Vector2d> replan_trigger;
  double plan_cost = 0.0;     // the planner's own objective of the plan (BIT*: J = ∫ f ds)
  std::optional<GlobalSearchRecord> global_search;  // set when a global search ran at this call
  std::optional<CertifiedSetRecord> certified;      // set by a planner in cautious mode
  // Non-empty: the planner proves, by its own belief, that the mission cannot go on (cautious
  // mode: the certified set stopped growing toward the goal); the supervisor ends it with this
  // verdict reason.
  std::string infeasible;
};

// The supervisor's acceptance test, handed to OnlinePlanner::repair: true when the plan may be
// executed. Pure (no side effects), so a planner may call it on several candidates.
using PlanAcceptor = std::function<bool(const std::vector<ReferenceSample>& plan)>;

// Implemented by IncrementalGpmp2Planner and BitStarPlanner. States and plans are in the world
// frame, times absolute (s, the episode's clock). A planner is driven by one thread: start
// once, then update after every move; repair when the supervisor rejected the proposal.
class OnlinePlanner {
 public:
  virtual ~OnlinePlanner() = default;
  virtual std::string name() const = 0;

  // First plan from the start state. The GP already holds the sample taken at the start.
  virtual PlanUpdate start(const RobotState& state) = 0;

  // After a move along the last plan it proposed: the robot is at state, the GP holds every
  // sample taken so far.
  virtual PlanUpdate update(const RobotState& state) = 0;

  // A fresh plan from state (which need not lie on any earlier plan: the robot may have
  // stopped, held or retreated), trying the planner's alternative initialisations until one
  // passes accept. Returns the first accepted plan (and adopts it: later update() calls
  // continue from it), or an update with plan_usable = false and the reason in note.
  virtual PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) = 0;
  // A fresh plan from state along a planar route (route.front() at the robot, then via
  // points), ending at rest at the goal when ends_at_goal, else at route.back() — the
  // supervisor's route on the belief, or a short exploration move toward the edge of the
  // belief's safe set (docs/math.md#exploring-the-safe-set) — at speed_mps (≤ 0: the planner's
  // nominal speed). Adopted only if accept passes.
  // The default cannot follow a route: plan_usable = false, with the reason in note.
  virtual PlanUpdate followRoute(const RobotState& state,
                                 const std::vector<Eigen::Vector2d>& route, bool ends_at_goal,
                                 double speed_mps,
                                 const PlanAcceptor& accept);

  // Absolute time at which the next move ends (iGPMP2: the next support state's time).
  virtual double nextMoveEndTime(const RobotState& state) const = 0;
};

}  // namespace riskplan
