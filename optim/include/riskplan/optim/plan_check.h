#pragma once
// The plan check: one test, independent of the planner that made the plan, of whether a
// proposed plan may be executed (docs/architecture.md, "Safety supervisor"). Used for every
// planner (iGPMP2, BIT*, the campaign oracle) by the safety supervisor of the closed loop.
//
// A plan passes when, in this order,
//   1. it is well formed: time-ordered, finite, of the robot's dimension, at least 2 samples;
//   2. it is collision-free by the dense check (CollisionChecker against the occupancy grid and
//      the world bounds, the plan resampled to at most collision_step_m between positions);
//   3. it is kinematically feasible for the robot: speed ≤ speed_tolerance·max_speed; for the
//      car also |θ̇| ≤ turn_rate_tolerance·max_turn_rate (from the heading differences of
//      consecutive samples, which is what the tracker must follow) and a slip angle
//      atan2(|v_lat|, |v_lon|) ≤ max_slip_rad wherever the speed is ≥ kSlipMinSpeedMps, so a
//      heading that winds while the position moves straight is rejected;
//   4. it is safe by the belief: r_β(ĝ(p)) ≤ α at positions p spaced ≤ risk_spacing_m along the
//      execution span — from the robot's time to the next decision time and then on for the
//      robot's stopping distance v²/(2·a_brake) at the speed it has there — and, when
//      risk_whole_plan, along the rest of the plan. Where the robot already stands above α
//      (it can only have got there on a belief that was wrong) the bound on the execution span
//      is r_β at the robot, so a plan that leads out of the region is not refused.
//      On the execution span the belief is also extrapolated to first order from the robot:
//      r(p) = max(r_β(p), r_β(x₀) + max(0, ∇μ(x₀)·(p − x₀))). Ahead of a rising slope the
//      zero-mean posterior decays back to the prior while the truth keeps rising; the slope the
//      robot has already measured is the better forecast for the next few decimetres. With
//      growth_forecast_floor > 0 the rise grows exponentially with the measured log-slope.
//      With stop_evidence > 0 the span's end, where the robot would halt, also needs posterior
//      σ ≤ stop_evidence·s_f: readings, not the prior alone, must vouch for it.
//      The execution span's bound is α − execution_margin.
//      Beyond the execution span (remaining_needs_evidence) a mean within the readings' noise
//      of zero counts as zero: the rest of the plan is refused for the prior's variance or for
//      hazard the readings show, not for an extrapolated noise wiggle.
// Every test is on the dense time-stamped reference the robot would track, not on the
// planner's internal representation.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/online_planner.h"

namespace riskplan {

struct PlanCheckSettings {
  double alpha = 30.0;             // acceptance bound on r_β, hazard units
  double risk_spacing_m = 0.2;     // ≤ a quarter of the GP length scale keeps r_β smooth between points
  bool risk_whole_plan = true;     // false: only the execution span is held to α
  double collision_step_m = 0.0;   // 0: half the occupancy resolution
  std::optional<double> max_speed_mps;  // no speed test when absent
  double speed_tolerance = 1.25;        // the optimiser's speed limit is a soft hinge
  double max_turn_rate_radps = 3.0;     // car: |θ̇| limit of the tracker's yaw rate
  double turn_rate_tolerance = 1.25;
  double max_slip_rad = 0.35;           // car: heading against the direction of travel
  double brake_deceleration_mps2 = 1.0; // a_brake, for the stopping distance
  bool extrapolate_slope = true;        // the first-order forecast on the execution span
  // The forecast's lag: the mean at the robot extrapolates from a reading up to this far behind
  // (the sensor's spacing), so uphill the forecast adds the slope over this distance too.
  double forecast_lag_m = 0.0;
  // Forecast bias: the mean of the last forecast_bias_window innovations (reading minus the
  // GP's prediction before it, GaussianProcess::innovations), when positive, is added to r_β
  // on the execution span. A GP whose prior understates the field lags a steep rise by about
  // that much, exactly where the next move goes. 0 = off.
  int forecast_bias_window = 0;
  // Growth forecast: the forecast's rise uphill is m(exp(L/m) − 1), m = max(μ, floor·α), instead
  // of the linear L = (∇μ·u)·D: a source's tail rises faster than linearly, and for a
  // log-concave field (a Gaussian plume) the exponential of the current log-slope bounds it
  // (docs/math.md#plan-check). Equal to first order; 0 = off (the linear forecast).
  double growth_forecast_floor = 0.0;
  // Stop on evidence: where the execution span ends (the robot's stopping point) the posterior
  // σ must be ≤ stop_evidence·s_f, so the robot can always halt where its readings, not the
  // prior alone, vouch for r_β ≤ α (docs/math.md#plan-check). 0 = off.
  double stop_evidence = 0.0;
  // Reaction distance: the robot re-checks its plan after every reading (the closed loop's
  // safety monitor, readings this far apart), so the execution span's move part ends at the
  // sooner of t_decision and the time the plan has travelled this far from t_now; the stopping
  // distance is added from there. 0 = the move runs to t_decision (a loop without the monitor).
  double reaction_distance_m = 0.0;
  // Evidence for the rest of the plan: beyond the execution span a point is refused only for a
  // mean the readings vouch for. Where μ ≤ kNoHazardZScore·σ_n‖K⁻¹k‖ (within two standard
  // deviations of what the readings' noise alone puts there) r_β is taken at min(μ, 0): the
  // prior's variance still counts (so a prior above α still refuses unexplored ground), an
  // extrapolated noise wiggle does not (docs/math.md#plan-check, "Evidence further on").
  // false: r_β itself along the whole plan.
  bool remaining_needs_evidence = true;
  // Execution margin δ (hazard units): the execution span is held to r_β ≤ α − δ (or to r_β at
  // the robot where that is higher). The scenarios set δ = c_β·σ_n, the risk of one reading's
  // noise: the belief about the next few decimetres is that uncertain, and on steep flanks the
  // forecasts lag by about as much (docs/math.md#plan-check, "Execution margin"). 0 = off.
  double execution_margin = 0.0;
};

// A mean this many noise-only standard deviations above zero, μ > z·σ_n‖K⁻¹k‖, is evidence of
// hazard. Measured on the replays that led to the rule: the readings' edge in unread ground sat
// at 1.3, a source's flank the readings already showed at 4.7 and 7.1.
inline constexpr double kNoHazardZScore = 2.0;

// Whether the belief's mean at x is evidence of hazard by that rule.
bool evidenceOfHazard(const GaussianProcess& gp, const Eigen::Vector2d& x);

enum class PlanTest { kNone, kMalformed, kCollision, kKinematics, kRiskExecution, kRiskRemaining };

// "collision", "kinematics", "risk_execution", "risk_remaining", "malformed" ("" for kNone).
const char* toString(PlanTest test);

struct PlanVerdict {
  bool accepted = false;
  PlanTest failed = PlanTest::kNone;  // the first test that failed
  std::string reason;                 // one line, empty when accepted
  double max_risk = 0.0;              // max r_β over every checked point (0 without a belief)
  double max_risk_execution = 0.0;    // max r_β over the execution span
  Eigen::Vector2d max_risk_point = Eigen::Vector2d::Zero();
  double min_clearance_m = 0.0;       // dense check
  double execution_end_s = 0.0;       // where the execution span ends (time of the stopping point)
  // Time of the plan point that failed the kinematics test or the bound on r_β (kKinematics,
  // kRiskExecution by risk, kRiskRemaining); NaN otherwise (also for the evidence rule). The
  // supervisor stops a plan short of a kinematic flaw there (docs/math.md#plan-check,
  // "Stopping short").
  double failed_at_s = std::numeric_limits<double>::quiet_NaN();
};

// Holds copies of the world index and robot; the RiskCost is shared (it reads the live GP).
// check() is const and reads the GP: call it between GP updates, like the planners' solves.
class PlanCheck {
 public:
  // risk may be null: no belief test (a risk-unaware run). Throws std::invalid_argument for a
  // null world or settings out of range.
  PlanCheck(std::shared_ptr<const World> world, RobotModel robot, PlanCheckSettings settings,
            std::shared_ptr<const RiskCost> risk);

  // plan: dense, time-stamped; t_now: the robot's time (the plan is checked from there);
  // t_decision: when the next decision is taken (the end of the next move).
  PlanVerdict check(const std::vector<ReferenceSample>& plan, double t_now, double t_decision) const;

  // Test 4 on the execution span only (after test 1): what new readings can change about a plan
  // that passed check() earlier — its collision and kinematics tests depend on the plan alone,
  // the rest of the plan is the next decision's business. The safety monitor of the closed loop
  // runs it at every reading during a move (docs/math.md#plan-check, "Safety monitor").
  PlanVerdict checkExecutionRisk(const std::vector<ReferenceSample>& plan, double t_now,
                                 double t_decision) const;

  // v²/(2·a_brake), m.
  double stoppingDistance(double speed_mps) const;

  const PlanCheckSettings& settings() const { return settings_; }
  const RobotModel& robot() const { return robot_; }
  const World& world() const { return *world_; }
  const std::shared_ptr<const RiskCost>& risk() const { return risk_; }

 private:
  PlanVerdict run(const std::vector<ReferenceSample>& plan, double t_now, double t_decision,
                  bool execution_risk_only) const;

  std::shared_ptr<const World> world_;
  RobotModel robot_;
  PlanCheckSettings settings_;
  std::shared_ptr<const RiskCost> risk_;
  CollisionChecker checker_;
};

}  // namespace riskplan
