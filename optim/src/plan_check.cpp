#include "riskplan/optim/plan_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "riskplan/core/format.h"
#include "riskplan/optim/trajectory_optimizer.h"  // kSlipMinSpeedMps

namespace riskplan {

namespace {

// The last reading anchors a second forecast when it is at most this far from the robot.
constexpr double kReadingForecastRangeM = 0.5;

// Only predictions made next to data count: a predictive variance at most this many σ_n².
// Far from data (the first readings, a new area) an innovation measures the prior's spread,
// not the lag of a GP that has the slope in view.
constexpr double kBiasMaxVarianceInNoiseUnits = 4.0;

// exp(50) ≈ 5e21: far past any α, and finite.
constexpr double kMaxGrowthExponent = 50.0;

// The rise a climb of linear rise L = (∇μ·u)·D adds to the mean: L itself (first order, floor
// 0) or, growing, m(exp(L/m) − 1) ≥ L with m = max(μ, floor), the bound of a log-concave field,
// log g(x₀ + D u) ≤ log g(x₀) + D ∂_u log g (math.md#plan-check, growth forecast).
double forecastRise(double linear_rise, double mean, double floor) {
  if (floor <= 0.0 || linear_rise <= 0.0) return std::max(0.0, linear_rise);
  const double m = std::max(mean, floor);
  return m * std::expm1(std::min(linear_rise / m, kMaxGrowthExponent));
}

// max(0, mean of the last `window` innovations predicted next to data) (docs/math.md#plan-check,
// forecast bias).
double forecastBias(const GaussianProcess& gp, int window) {
  const std::vector<double>& innovations = gp.innovations();
  const std::vector<double>& variances = gp.innovationVariances();
  const double max_variance = kBiasMaxVarianceInNoiseUnits * gp.hyperparameters().noise_variance;
  double sum = 0.0;
  int counted = 0;
  for (std::size_t i = innovations.size(); i-- > 0 && counted < window;) {
    if (variances[i] > max_variance) continue;
    sum += innovations[i];
    ++counted;
  }
  return counted == 0 ? 0.0 : std::max(0.0, sum / counted);
}

}  // namespace

bool evidenceOfHazard(const GaussianProcess& gp, const Eigen::Vector2d& x) {
  return gp.predictMean(x) > kNoHazardZScore * gp.meanNoiseStddev(x);
}

namespace {

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("PlanCheckSettings.") + name + " = " +
                                formatNumber(value) + " must be positive and finite");
  }
}

std::shared_ptr<const World> requireWorld(std::shared_ptr<const World> world) {
  if (world == nullptr) throw std::invalid_argument("PlanCheck: world is null");
  return world;
}

Eigen::Vector2d position(const ReferenceSample& s) { return s.q.head<2>(); }

// The plan from t_now on (the first sample interpolated at t_now).
std::vector<ReferenceSample> remainingPlan(const std::vector<ReferenceSample>& plan, double t_now) {
  std::vector<ReferenceSample> out;
  out.reserve(plan.size() + 1);
  out.push_back(sampleReference(plan, t_now));
  for (const ReferenceSample& s : plan) {
    if (s.t > t_now + 1e-9) out.push_back(s);
  }
  return out;
}

// When the plan has travelled distance_m from its first sample (its end if it never does).
double timeAtDistance(const std::vector<ReferenceSample>& plan, double distance_m) {
  double travelled = 0.0;
  for (std::size_t i = 1; i < plan.size(); ++i) {
    const double step = (position(plan[i]) - position(plan[i - 1])).norm();
    if (travelled + step >= distance_m) {
      const double f = step > 0.0 ? (distance_m - travelled) / step : 0.0;
      return plan[i - 1].t + f * (plan[i].t - plan[i - 1].t);
    }
    travelled += step;
  }
  return plan.back().t;
}

}  // namespace

const char* toString(PlanTest test) {
  switch (test) {
    case PlanTest::kNone: return "";
    case PlanTest::kMalformed: return "malformed";
    case PlanTest::kCollision: return "collision";
    case PlanTest::kKinematics: return "kinematics";
    case PlanTest::kRiskExecution: return "risk_execution";
    case PlanTest::kRiskRemaining: return "risk_remaining";
  }
  return "?";
}

PlanCheck::PlanCheck(std::shared_ptr<const World> world, RobotModel robot,
                     PlanCheckSettings settings, std::shared_ptr<const RiskCost> risk)
    : world_(requireWorld(std::move(world))),
      robot_(std::move(robot)),
      settings_(settings),
      risk_(std::move(risk)),
      checker_(*world_) {
  if (!std::isfinite(settings_.alpha)) throw std::invalid_argument("PlanCheckSettings.alpha must be finite");
  if (!(settings_.execution_margin >= 0.0) || !std::isfinite(settings_.execution_margin)) {
    throw std::invalid_argument("PlanCheckSettings.execution_margin = " +
                                formatNumber(settings_.execution_margin) +
                                " must be finite and non-negative");
  }
  requirePositive(settings_.risk_spacing_m, "risk_spacing_m");
  if (!(settings_.growth_forecast_floor >= 0.0 && settings_.growth_forecast_floor <= 1.0)) {
    throw std::invalid_argument("PlanCheckSettings.growth_forecast_floor = " +
                                formatNumber(settings_.growth_forecast_floor) + " must be in [0, 1]");
  }
  if (!(settings_.stop_evidence >= 0.0 && settings_.stop_evidence <= 1.0)) {
    throw std::invalid_argument("PlanCheckSettings.stop_evidence = " +
                                formatNumber(settings_.stop_evidence) + " must be in [0, 1]");
  }
  if (!(settings_.reaction_distance_m >= 0.0) || !std::isfinite(settings_.reaction_distance_m)) {
    throw std::invalid_argument("PlanCheckSettings.reaction_distance_m must be finite and >= 0");
  }
  if (!(settings_.collision_step_m >= 0.0) || !std::isfinite(settings_.collision_step_m)) {
    throw std::invalid_argument("PlanCheckSettings.collision_step_m must be finite and >= 0");
  }
  if (settings_.max_speed_mps) requirePositive(*settings_.max_speed_mps, "max_speed_mps");
  requirePositive(settings_.speed_tolerance, "speed_tolerance");
  requirePositive(settings_.max_turn_rate_radps, "max_turn_rate_radps");
  requirePositive(settings_.turn_rate_tolerance, "turn_rate_tolerance");
  requirePositive(settings_.max_slip_rad, "max_slip_rad");
  requirePositive(settings_.brake_deceleration_mps2, "brake_deceleration_mps2");
}

double PlanCheck::stoppingDistance(double speed_mps) const {
  return speed_mps * speed_mps / (2.0 * settings_.brake_deceleration_mps2);
}

PlanVerdict PlanCheck::check(const std::vector<ReferenceSample>& plan, double t_now,
                             double t_decision) const {
  return run(plan, t_now, t_decision, false);
}

PlanVerdict PlanCheck::checkExecutionRisk(const std::vector<ReferenceSample>& plan, double t_now,
                                          double t_decision) const {
  return run(plan, t_now, t_decision, true);
}

PlanVerdict PlanCheck::run(const std::vector<ReferenceSample>& plan_in, double t_now,
                           double t_decision, bool execution_risk_only) const {
  PlanVerdict verdict;
  auto fail = [&](PlanTest test, std::string reason) {
    verdict.accepted = false;
    verdict.failed = test;
    verdict.reason = std::move(reason);
    return verdict;
  };
  const int d = robot_.configurationDim();
  if (plan_in.size() < 2) return fail(PlanTest::kMalformed, "the plan has fewer than 2 samples");
  for (std::size_t i = 0; i < plan_in.size(); ++i) {
    const ReferenceSample& s = plan_in[i];
    if (s.q.size() != d || s.q_dot.size() != d || !s.q.allFinite() || !s.q_dot.allFinite() ||
        !std::isfinite(s.t) || (i > 0 && !(s.t >= plan_in[i - 1].t))) {
      return fail(PlanTest::kMalformed, "plan sample " + std::to_string(i) +
                                            " is not finite, of the wrong size or out of time order");
    }
  }
  if (t_now > plan_in.back().t) t_now = plan_in.back().t;
  const std::vector<ReferenceSample> plan = remainingPlan(plan_in, t_now);

  // 2. Collisions, on the plan resampled densely enough for the grid.
  if (!execution_risk_only) {
    std::vector<Eigen::VectorXd> qs;
    qs.reserve(plan.size());
    for (const ReferenceSample& s : plan) qs.push_back(s.q);
    const double step = settings_.collision_step_m > 0.0 ? settings_.collision_step_m
                                                         : 0.5 * world_->occupancy.resolution();
    for (const Eigen::VectorXd& q : qs) {
      if (!world_->bounds.contains(q.head<2>())) {
        verdict.min_clearance_m = -kMaxReportedClearance;
        return fail(PlanTest::kCollision, "the plan leaves the world at " + formatPoint(q.head<2>()));
      }
    }
    const CollisionReport collisions = checker_.check(robot_, densifyPolyline(qs, step));
    verdict.min_clearance_m = collisions.min_clearance;
    if (!collisions.collision_free) {
      return fail(PlanTest::kCollision, "the plan collides at " +
                                            formatPoint(collisions.first_collision_point) +
                                            (collisions.inside_bounds ? "" : " (leaves the world)"));
    }
  }

  // 3. Kinematics.
  for (std::size_t i = 0; i < plan.size() && !execution_risk_only; ++i) {
    const ReferenceSample& s = plan[i];
    const double speed = s.q_dot.head<2>().norm();
    if (settings_.max_speed_mps && speed > settings_.speed_tolerance * *settings_.max_speed_mps) {
      verdict.failed_at_s = s.t;
      return fail(PlanTest::kKinematics, "planned speed " + formatNumber(speed) + " m/s at t = " +
                                             formatNumber(s.t) + " s exceeds the limit " +
                                             formatNumber(*settings_.max_speed_mps) + " m/s");
    }
    if (d != 3) continue;
    if (i > 0) {
      const double dt = s.t - plan[i - 1].t;
      const double dtheta = std::abs(s.q[2] - plan[i - 1].q[2]);
      // The heading difference must be coverable at the turn-rate limit within the interval
      // (an interval of zero length may not turn at all).
      if (dtheta > settings_.turn_rate_tolerance * settings_.max_turn_rate_radps * dt + 1e-9) {
        verdict.failed_at_s = plan[i - 1].t;
        return fail(PlanTest::kKinematics,
                    "planned heading turns by " + formatNumber(dtheta) + " rad in " +
                        formatNumber(dt) + " s at t = " + formatNumber(s.t) +
                        " s, over the turn-rate limit " +
                        formatNumber(settings_.max_turn_rate_radps) + " rad/s");
      }
    }
    if (speed >= kSlipMinSpeedMps) {
      const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
      const double lateral = s.q_dot[1] * c - s.q_dot[0] * sn;
      const double longitudinal = s.q_dot[0] * c + s.q_dot[1] * sn;
      const double slip = std::atan2(std::abs(lateral), std::abs(longitudinal));
      if (slip > settings_.max_slip_rad) {
        verdict.failed_at_s = s.t;
        return fail(PlanTest::kKinematics, "planned heading is " + formatNumber(slip) +
                                               " rad off the direction of travel at t = " +
                                               formatNumber(s.t) + " s (limit " +
                                               formatNumber(settings_.max_slip_rad) + " rad)");
      }
    }
  }

  // 4. Belief: the execution span is [t_now, t_decision] plus the stopping distance, the move
  // cut at the reaction distance when the loop re-checks at every reading.
  if (settings_.reaction_distance_m > 0.0) {
    t_decision = std::min(t_decision, timeAtDistance(plan, settings_.reaction_distance_m));
  }
  const ReferenceSample at_decision = sampleReference(plan, std::max(t_now, t_decision));
  const double stop_distance = stoppingDistance(at_decision.q_dot.head<2>().norm());
  bool in_execution = true;
  verdict.execution_end_s = plan.back().t;
  if (risk_ == nullptr) {
    verdict.accepted = true;
    return verdict;
  }
  const Eigen::Vector2d x0 = position(plan.front());
  const GpPrediction here = risk_->gp().predict(x0, settings_.extrapolate_slope);
  const double bias = forecastBias(risk_->gp(), settings_.forecast_bias_window);
  const double risk_here = risk_->metric().value(here.mean, here.stddev) + bias;
  // α − δ on the execution span (execution_margin), or r_β at the robot where it stands higher.
  const double execution_bound = std::max(settings_.alpha - settings_.execution_margin, risk_here);
  verdict.max_risk = risk_here;
  verdict.max_risk_execution = risk_here;
  verdict.max_risk_point = position(plan.front());
  // The same forecast from the last reading x_s, when it is near: inside the data the mean's
  // slope follows the field, while beyond it (at x₀) the posterior already bends back.
  const std::vector<Eigen::Vector2d>& readings = risk_->gp().positions();
  const bool from_reading = settings_.extrapolate_slope && !readings.empty() &&
                            (readings.back() - x0).norm() <= kReadingForecastRangeM;
  const Eigen::Vector2d xs = from_reading ? readings.back() : x0;
  const GpPrediction at_reading = from_reading ? risk_->gp().predict(xs, true) : here;
  const double risk_reading = risk_->metric().value(at_reading.mean, at_reading.stddev) + bias;
  const double growth_floor = settings_.growth_forecast_floor * settings_.alpha;
  auto test = [&](const Eigen::Vector2d& p, double t) -> bool {
    const GpPrediction at = risk_->gp().predict(p, false);  // RiskCost::risk's prediction
    double r = risk_->metric().value(at.mean, at.stddev);
    if (in_execution) r += bias;
    if (in_execution && settings_.extrapolate_slope) {
      // r̂ = r_β(x₀) + rise(max(0, ∇μ·u)(|p − x₀| + lag)), u = (p − x₀)/|p − x₀|, the rise
      // linear or growing (forecastRise; math.md#plan-check).
      const double distance = (p - x0).norm();
      const double uphill = distance > 0.0 ? std::max(0.0, here.d_mean.dot(p - x0)) / distance : 0.0;
      r = std::max(r, risk_here + forecastRise(uphill * (distance + settings_.forecast_lag_m),
                                               here.mean, growth_floor));
      if (from_reading) {
        r = std::max(r, risk_reading + forecastRise(at_reading.d_mean.dot(p - xs), at_reading.mean,
                                                    growth_floor));
      }
    }
    // Further on, r_β at min(μ, 0) where the readings show no hazard (only a point that would
    // fail needs the O(n²) test).
    if (!in_execution && settings_.remaining_needs_evidence && r > settings_.alpha &&
        !evidenceOfHazard(risk_->gp(), p)) {
      r = risk_->metric().value(std::min(at.mean, 0.0), at.stddev);
    }
    if (r > verdict.max_risk) {
      verdict.max_risk = r;
      verdict.max_risk_point = p;
    }
    if (in_execution) verdict.max_risk_execution = std::max(verdict.max_risk_execution, r);
    const double bound = in_execution ? execution_bound : settings_.alpha;
    if (r > bound) {
      verdict.failed_at_s = t;
      fail(in_execution ? PlanTest::kRiskExecution : PlanTest::kRiskRemaining,
           std::string(in_execution ? "the next move" : "the plan") + " reaches r = " +
               formatNumber(r) + " > alpha " + formatNumber(settings_.alpha) + " at " +
               formatPoint(p) + " (t = " + formatNumber(t) + " s)");
      return false;
    }
    return true;
  };
  // The stopping point's evidence: σ(p) ≤ stop_evidence·s_f (the prior alone vouches for
  // nothing the robot could not stop short of).
  const double evidence_sd =
      settings_.stop_evidence * std::sqrt(risk_->gp().hyperparameters().signal_variance);
  auto stopsOnEvidence = [&](const Eigen::Vector2d& p, double t) -> bool {
    if (!(settings_.stop_evidence > 0.0)) return true;
    const double sd = risk_->gp().predict(p, false).stddev;
    if (sd <= evidence_sd) return true;
    fail(PlanTest::kRiskExecution,
         "the next move stops at " + formatPoint(p) + " (t = " + formatNumber(t) +
             " s) where the belief has no evidence: sigma " + formatNumber(sd) + " > " +
             formatNumber(settings_.stop_evidence) + " s_f");
    return false;
  };
  // Walk the plan in steps of at most risk_spacing_m; the execution span ends once the
  // distance travelled after t_decision exceeds the stopping distance (plus one step, so the
  // walk's discretisation never shortens it).
  double past_decision_m = 0.0;
  for (std::size_t i = 1; i < plan.size(); ++i) {
    const Eigen::Vector2d a = position(plan[i - 1]);
    const Eigen::Vector2d b = position(plan[i]);
    const double length = (b - a).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / settings_.risk_spacing_m)));
    for (int j = 1; j <= pieces; ++j) {
      const double s = static_cast<double>(j) / pieces;
      const double t = plan[i - 1].t + s * (plan[i].t - plan[i - 1].t);
      if (in_execution && t > t_decision + 1e-9) {
        past_decision_m += length / pieces;
        if (past_decision_m > stop_distance + settings_.risk_spacing_m) {
          in_execution = false;
          verdict.execution_end_s = t;
          if (!stopsOnEvidence(a + s * (b - a), t)) return verdict;
          if (execution_risk_only) break;
        }
      }
      if (!test(a + s * (b - a), t)) return verdict;
    }
    if ((execution_risk_only || !settings_.risk_whole_plan) && !in_execution) break;
  }
  // A plan that ends inside its execution span stops at its end.
  if (in_execution && !stopsOnEvidence(position(plan.back()), plan.back().t)) return verdict;
  verdict.accepted = true;
  return verdict;
}

}  // namespace riskplan
