#include "riskplan/sim/episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/format.h"
#include "riskplan/optim/global_search.h"

namespace riskplan {

namespace {

double maxPlanRisk(const RiskCost& risk, const std::vector<ReferenceSample>& plan, double t_now) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const ReferenceSample& s : plan) {
    if (s.t + 1e-9 < t_now) continue;
    worst = std::max(worst, risk.risk(s.q.head<2>()));
  }
  return std::isfinite(worst) ? worst : 0.0;
}

Eigen::Vector2d position(const RobotState& s) { return s.q.head<2>(); }

}  // namespace

double percentile(std::vector<double> values, double fraction, double if_empty) {
  if (values.empty()) return if_empty;
  std::sort(values.begin(), values.end());
  // (n − 1)·p with linear interpolation between neighbours, as numpy's default.
  const double rank = fraction * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (rank - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

EpisodeMetrics measureExecutedPath(const World& world, const RobotModel& robot,
                                   const HazardField& hazard, double alpha,
                                   const std::vector<RobotState>& executed, double density_m) {
  EpisodeMetrics m;
  if (executed.empty()) return m;
  std::vector<Eigen::VectorXd> configurations;
  configurations.reserve(executed.size());
  for (const RobotState& s : executed) configurations.push_back(s.q);
  const std::vector<Eigen::VectorXd> dense = densifyPolyline(configurations, density_m);

  const CollisionReport collisions = checkCollisions(world, robot, dense);
  m.collision_free = collisions.collision_free;
  m.min_clearance_m = collisions.min_clearance;
  // Leaving the world counts as a collision; a positive clearance next to it would read as safe.
  if (!collisions.inside_bounds) m.min_clearance_m = std::min(m.min_clearance_m, 0.0);

  // ∫ g ds by the trapezoid rule on the dense path; length above α by the fraction of each
  // segment whose linearly interpolated g exceeds α.
  double previous_g = hazard.value(dense.front().head<2>());
  m.max_true_hazard = previous_g;
  for (std::size_t i = 1; i < dense.size(); ++i) {
    const double g = hazard.value(dense[i].head<2>());
    const double ds = (dense[i].head<2>() - dense[i - 1].head<2>()).norm();
    m.path_length_m += ds;
    m.integrated_true_hazard += 0.5 * (g + previous_g) * ds;
    m.max_true_hazard = std::max(m.max_true_hazard, g);
    if (g > alpha && previous_g > alpha) {
      m.length_above_alpha_m += ds;
    } else if (g > alpha || previous_g > alpha) {
      const double above = std::max(g, previous_g) - alpha;
      m.length_above_alpha_m += ds * above / std::abs(g - previous_g);
    }
    previous_g = g;
  }
  return m;
}

bool followsPlan(StepStatus status) {
  return status == StepStatus::kAccepted || status == StepStatus::kRepaired ||
         status == StepStatus::kExploring;
}

const char* toString(StepStatus status) {
  switch (status) {
    case StepStatus::kAccepted: return "accepted";
    case StepStatus::kRepaired: return "repaired";
    case StepStatus::kStopped: return "stopped";
    case StepStatus::kHolding: return "holding";
    case StepStatus::kRetreating: return "retreating";
    case StepStatus::kExploring: return "exploring";
    case StepStatus::kInfeasible: return "infeasible";
    case StepStatus::kGoal: return "goal";
  }
  return "?";
}

namespace {

// The polyline's first `length_m` metres.
std::vector<Eigen::Vector2d> polylinePrefix(const std::vector<Eigen::Vector2d>& polyline,
                                            double length_m) {
  std::vector<Eigen::Vector2d> out{polyline.front()};
  double travelled = 0.0;
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const double step = (polyline[i] - polyline[i - 1]).norm();
    if (travelled + step >= length_m) {
      const double f = step > 0.0 ? (length_m - travelled) / step : 0.0;
      out.push_back(polyline[i - 1] + f * (polyline[i] - polyline[i - 1]));
      return out;
    }
    travelled += step;
    out.push_back(polyline[i]);
  }
  return out;
}

}  // namespace

BeliefRoute beliefRoute(const World& world, const RiskCost& risk, double alpha,
                        double clearance_m, const Eigen::Vector2d& start,
                        const Eigen::Vector2d& goal, const SupervisorSettings& settings) {
  BeliefRoute route;
  GlobalSearchSettings search;
  search.resolution_m = settings.feasibility_resolution_m;
  search.clearance_m = clearance_m;
  search.max_candidates = 1;
  search.time_budget_s = 1.0;
  const auto unsafe = [&risk, alpha](const Eigen::Vector2d& x) { return risk.risk(x) > alpha; };
  if (unsafe(start)) {
    route.reason = "the robot stands where r_beta > alpha";
    return route;
  }
  // The margin δ = min(c_β σ_n, (α − r_prior)/2) below α (docs/math.md#exploring-the-safe-set):
  // routes keep it so that the plan made along them has room to pass the plan check.
  const GaussianProcess& gp = risk.gp();
  const double noise_sd = std::sqrt(gp.hyperparameters().noise_variance);
  const double prior = risk.metric().value(0.0, std::sqrt(gp.hyperparameters().signal_variance));
  const double bound =
      alpha - std::max(0.0, std::min(risk.metric().coefficient() * noise_sd, 0.5 * (alpha - prior)));
  const auto above_bound = [&risk, bound](const Eigen::Vector2d& x) { return risk.risk(x) > bound; };
  // 1. A route to the goal with r_β ≤ α − δ, else with r_β ≤ α.
  const bool start_above_bound = above_bound(start);
  for (const bool with_margin : {true, false}) {
    if (with_margin && start_above_bound) continue;  // the robot's own cell would block it
    const GlobalSearchResult safe = globalSearch(
        world, {}, start, goal, search,
        with_margin ? PlanarPredicate(above_bound) : PlanarPredicate(unsafe));
    if (safe.ok()) {
      route.kind = BeliefRoute::Kind::kToGoal;
      route.waypoints = safe.paths.front().waypoints;
      route.length_m = safe.paths.front().length_m;
      return route;
    }
    // Only a search that ran out of space proves "no path"; anything else proves nothing.
    if (safe.status != GlobalSearchStatus::kUnreachable &&
        safe.status != GlobalSearchStatus::kGoalBlocked) {
      route.reason = safe.message;
      return route;
    }
  }
  // 2. No path under α: explore. A point is known danger when even a reading there, leaving
  // σ ≈ σ_n, would not bring r_β under α − δ at today's mean — sampling cannot open it. The
  // cheapest route that avoids known danger and prices each metre of r_β > α − δ at
  // 1 + penalty is walked from the robot to its first such point.
  const auto& uncertain = above_bound;
  // Exploring is for a ring of uncertainty about moderate readings, never for creeping up a
  // source's flank: where the mean exceeds α/2 the posterior lags a steep truth by more than
  // the margin (math.md), so such points count as known danger too — except the robot's own
  // cell, which must stay open for the search to start.
  const double mean_cap = 0.5 * alpha;
  if (gp.predict(start, false).mean > mean_cap) {
    route.kind = BeliefRoute::Kind::kNoProgress;
    route.reason = "no path under alpha by the belief, and the robot stands where the mean "
                   "hazard is above alpha/2 (no exploring there)";
    return route;
  }
  const auto known_danger = [&gp, &risk, noise_sd, bound, mean_cap](const Eigen::Vector2d& x) {
    const double mean = gp.predict(x, false).mean;
    return mean > mean_cap || risk.metric().value(mean, noise_sd) > bound;
  };
  const double penalty = settings.explore_penalty;
  const GlobalSearchResult priced = globalSearch(
      world,
      [&uncertain, penalty](const Eigen::Vector2d& x) { return uncertain(x) ? 1.0 + penalty : 1.0; },
      start, goal, search, known_danger);
  if (!priced.ok()) {
    route.kind = BeliefRoute::Kind::kNoProgress;
    route.reason = priced.status == GlobalSearchStatus::kUnreachable ||
                           priced.status == GlobalSearchStatus::kGoalBlocked
                       ? "no path under alpha by the belief: known danger or obstacles close "
                         "every route to the goal"
                       : "no path under alpha by the belief, and no route to explore (" +
                             priced.message + ")";
    return route;
  }
  const std::vector<Eigen::Vector2d>& path = priced.paths.front().waypoints;
  const double h = 0.25 * search.resolution_m;
  double first_unsafe = std::numeric_limits<double>::infinity();
  double travelled = 0.0;
  for (std::size_t i = 1; i < path.size() && !std::isfinite(first_unsafe); ++i) {
    const double length = (path[i] - path[i - 1]).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / h)));
    for (int k = 1; k <= pieces; ++k) {
      if (uncertain(path[i - 1] + (path[i] - path[i - 1]) * (static_cast<double>(k) / pieces))) {
        first_unsafe = travelled + length * k / pieces;
        break;
      }
    }
    travelled += length;
  }
  const double move = std::min(first_unsafe - settings.explore_back_off_m, settings.explore_step_m);
  if (!(move >= settings.explore_min_m)) {
    route.kind = BeliefRoute::Kind::kNoProgress;
    route.reason = "no path under alpha by the belief, and the edge of its safe set toward the "
                   "goal is explored";
    return route;
  }
  route.kind = BeliefRoute::Kind::kExplore;
  route.waypoints = polylinePrefix(path, move);
  route.length_m = priced.paths.front().length_m;
  return route;
}

namespace {

// Braking to rest along plan from the robot's state at deceleration a: arc length
// s(τ) = v τ − a τ²/2 for τ ≤ v/a, then held; headings from the plan.
std::vector<ReferenceSample> brakingReference(const std::vector<ReferenceSample>& plan,
                                              const RobotState& now, double deceleration) {
  const double v = now.q_dot.head<2>().norm();
  std::vector<ReferenceSample> path;  // the plan's geometry from the robot on
  path.push_back({now.t, now.q, now.q_dot});
  for (const ReferenceSample& s : plan) {
    if (s.t > now.t + 1e-9) path.push_back(s);
  }
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) {
    arc.push_back(arc.back() + (path[i].q.head<2>() - path[i - 1].q.head<2>()).norm());
  }
  const double stop_time = v > 1e-9 ? v / deceleration : 0.0;
  const int pieces = std::max(1, static_cast<int>(std::ceil(stop_time / 0.02)));
  std::vector<ReferenceSample> out;
  std::size_t segment = 1;
  for (int k = 0; k <= pieces; ++k) {
    const double tau = stop_time * k / pieces;
    const double s = std::min(v * tau - 0.5 * deceleration * tau * tau, arc.back());
    const double speed = std::max(0.0, v - deceleration * tau);
    while (segment + 1 < arc.size() && arc[segment] < s) ++segment;
    ReferenceSample r;
    r.t = now.t + tau;
    if (path.size() < 2) {
      r.q = now.q;
      r.q_dot = Eigen::VectorXd::Zero(now.q.size());
    } else {
      const double span = arc[segment] - arc[segment - 1];
      const double f = span > 0.0 ? std::clamp((s - arc[segment - 1]) / span, 0.0, 1.0) : 1.0;
      r.q = (1.0 - f) * path[segment - 1].q + f * path[segment].q;
      const Eigen::Vector2d tangent = path[segment].q.head<2>() - path[segment - 1].q.head<2>();
      r.q_dot = Eigen::VectorXd::Zero(now.q.size());
      if (now.q.size() == 3) {
        // A car brakes along its heading. The first segment runs from the robot to the plan's
        // next sample, often millimetres ahead and off to the side: its chord points tens of
        // degrees off the heading and the tracker, which takes the speed along the heading,
        // would cut it by that cosine at once.
        Eigen::Vector2d along(std::cos(r.q[2]), std::sin(r.q[2]));
        if (tangent.dot(along) < 0.0) along = -along;  // braking while reversing
        r.q_dot.head<2>() = speed * along;
      } else if (tangent.norm() > 0.0) {
        r.q_dot.head<2>() = speed * tangent.normalized();
      }
    }
    out.push_back(std::move(r));
  }
  out.back().q_dot.setZero();
  return out;
}

double travelled(const std::vector<ReferenceSample>& plan) {
  double length = 0.0;
  for (std::size_t k = 1; k < plan.size(); ++k) {
    length += (plan[k].q.head<2>() - plan[k - 1].q.head<2>()).norm();
  }
  return length;
}

// At rest where the robot stands until `until`. A robot still creeping (at rest by the goal's
// speed tolerance, not at zero) first brakes along plan at a_brake, which takes at most
// tolerance/a_brake: a reference at rest at once would stop it faster than it can brake.
std::vector<ReferenceSample> holdReference(const std::vector<ReferenceSample>& plan,
                                           const RobotState& now, double until,
                                           double deceleration) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(now.q.size());
  if (now.q_dot.head<2>().norm() <= 1e-9 || plan.empty()) {
    return {{now.t, now.q, zero}, {until, now.q, zero}};
  }
  std::vector<ReferenceSample> out = brakingReference(plan, now, deceleration);
  if (out.back().t < until) out.push_back({until, out.back().q, zero});
  return out;
}

// Back along the executed states from index `from` for up to distance_m at speed: positions
// and headings of the executed path in reverse, the velocity along the backward direction (a
// car reverses: its heading stays that of the forward pass). *reached_index receives the
// index of the executed state the retreat ends at.
std::vector<ReferenceSample> retreatReference(const std::vector<RobotState>& executed,
                                              std::size_t from, const RobotState& now,
                                              double distance_m, double speed,
                                              std::size_t* reached_index) {
  std::vector<ReferenceSample> out;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(now.q.size());
  out.push_back({now.t, now.q, zero});
  double travelled = 0.0;
  Eigen::Vector2d last = now.q.head<2>();
  std::size_t i = from;
  *reached_index = from;
  while (i > 0 && travelled < distance_m) {
    --i;
    const Eigen::Vector2d p = executed[i].q.head<2>();
    const double step = (p - last).norm();
    if (step < 0.02) continue;  // resample the executed path at ≥ 2 cm
    travelled += step;
    ReferenceSample r;
    r.t = out.back().t + step / speed;
    r.q = executed[i].q;
    if (r.q.size() == 3) {  // keep the heading on the branch of the previous sample
      const double previous = out.back().q[2];
      r.q[2] += 6.283185307179586 * std::round((previous - r.q[2]) / 6.283185307179586);
    }
    r.q_dot = zero;
    r.q_dot.head<2>() = speed * (p - last) / step;
    out.back().q_dot.head<2>() = r.q_dot.head<2>();
    out.push_back(std::move(r));
    last = p;
    *reached_index = i;
  }
  // The walk reached the path's first state: what is left of it lies within the 2 cm
  // resampling step of the last sample, so nothing remains to retreat over. Without this, a
  // robot back at its start kept "retreating" on the spot (a zero-length reference) until the
  // stall rule ended the mission.
  if (i == 0) *reached_index = 0;
  out.back().q_dot.setZero();
  if (out.size() >= 2 && now.q.size() == 3) {
    for (std::size_t k = 0; k + 1 < out.size(); ++k) {
      const double dt = out[k + 1].t - out[k].t;
      out[k].q_dot[2] = dt > 0.0 ? (out[k + 1].q[2] - out[k].q[2]) / dt : 0.0;
    }
  }
  return out;
}

double wrappedDifference(double a, double b) {
  return std::remainder(a - b, 6.283185307179586);
}

}  // namespace

std::vector<ReferenceSample> slowedReference(const std::vector<ReferenceSample>& plan, double t0,
                                             double rate) {
  std::vector<ReferenceSample> out{sampleReference(plan, t0)};
  for (const ReferenceSample& s : plan) {
    if (s.t > t0 + 1e-9) out.push_back(s);
  }
  for (ReferenceSample& s : out) {
    s.t = t0 + (s.t - t0) / rate;
    s.q_dot *= rate;
  }
  return out;
}

std::vector<ReferenceSample> stopShortReference(const std::vector<ReferenceSample>& plan,
                                                const RobotState& now, double t_fail,
                                                double deceleration, double stop_margin_m) {
  // The plan from the robot's state to t_fail, with arc lengths.
  std::vector<ReferenceSample> ahead{{now.t, now.q, now.q_dot}};
  for (const ReferenceSample& s : plan) {
    if (s.t > now.t + 1e-9 && s.t < t_fail) ahead.push_back(s);
  }
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < ahead.size(); ++i) {
    arc.push_back(arc.back() + (ahead[i].q.head<2>() - ahead[i - 1].q.head<2>()).norm());
  }
  const Eigen::Vector2d fail_point = sampleReference(plan, t_fail).q.head<2>();
  const double stop_at = arc.back() + (fail_point - ahead.back().q.head<2>()).norm() - stop_margin_m;
  // The last sample from which braking at a ends by stop_at: s_k + v_k²/2a ≤ stop_at.
  std::size_t brake_from = ahead.size();  // none
  for (std::size_t k = 0; k < ahead.size(); ++k) {
    const double v = ahead[k].q_dot.head<2>().norm();
    if (arc[k] + v * v / (2.0 * deceleration) <= stop_at) brake_from = k;
  }
  if (brake_from == ahead.size()) return {};
  const ReferenceSample& b = ahead[brake_from];
  std::vector<ReferenceSample> out(ahead.begin(), ahead.begin() + static_cast<long>(brake_from));
  const std::vector<ReferenceSample> braking =
      brakingReference(plan, RobotState{b.t, b.q, b.q_dot}, deceleration);
  out.insert(out.end(), braking.begin(), braking.end());
  return out;
}

EpisodeResult runEpisode(const World& world, const RobotModel& robot, const HazardField& hazard,
                         const RobotState& start, const EpisodeSettings& settings,
                         const std::shared_ptr<GaussianProcess>& gp,
                         const RiskCost& risk_for_metrics, double alpha, OnlinePlanner& planner,
                         const PlanCheck& check, const EpisodeProgress& progress) {
  if (!gp) throw std::invalid_argument("runEpisode: null GP");
  if (settings.sample_spacing_m < 0.0) {
    throw std::invalid_argument("runEpisode: sample spacing must be non-negative");
  }
  const SupervisorSettings& sup = settings.supervisor;
  EpisodeResult result;
  HazardSensor sensor(hazard, settings.sensor_noise_variance, settings.seed);
  RobotSimulator simulator(robot.type(), settings.simulator);
  simulator.reset(start);
  result.executed.push_back(start);
  const double mission_end = start.t + settings.mission_time_limit_s;

  auto takeSample = [&](const RobotState& s, int step) {
    const Eigen::Vector2d p = position(s);
    const double z = sensor.measure(p);
    if (!std::isfinite(z)) {
      throw std::runtime_error("hazard sensor returned a non-finite reading at " +
                               formatPoint(p) + " in step " + std::to_string(step));
    }
    gp->addSample(p, z);
    result.samples.push_back({step, p, z});
    if (settings.gp_fit_period > 0 && gp->numSamples() >= 2 &&
        gp->numSamples() % static_cast<std::size_t>(settings.gp_fit_period) == 0) {
      gp->fitHyperparameters();
    }
  };

  // Near-zero speed: the goal's speed tolerance, also the supervisor's test for a robot at rest.
  auto atRest = [&](const RobotState& s) {
    return s.q_dot.head<2>().norm() <= settings.goal_speed_tolerance_mps;
  };
  auto atGoal = [&](const RobotState& s) {
    if ((position(s) - settings.goal).norm() > settings.goal_tolerance_m) return false;
    if (s.q.size() == 3 &&
        std::abs(wrappedDifference(s.q[2], settings.goal_heading_rad)) >
            settings.goal_heading_tolerance_rad) {
      return false;
    }
    return atRest(s);
  };

  // The supervisor's state: what the robot executes, and how it got there.
  std::vector<ReferenceSample> executing;
  int hold_count = 0;
  double retreated_m = 0.0;
  std::size_t retreat_from = 0;  // executed index the retreat continues from
  bool finished = false;
  // Progress of the fallbacks: the shortest belief route to the goal seen at a fallback
  // decision, when it was last shortened, and since when the robot follows plans unbroken.
  double best_route_m = std::numeric_limits<double>::infinity();
  double best_route_t = start.t;
  double following_since = start.t;

  // Stopping short (docs/math.md#plan-check, "Stopping short"): a plan refused only for a
  // kinematic flaw it reaches later — the next replan's to smooth — cut to brake at a_brake to
  // rest one check spacing short of that point, so the robot keeps moving and sensing on the
  // plan's own route. Empty when the plan is refused for anything else, when the cut fails the
  // whole check or travels less than explore_min_m, and for a robot at rest (its plans start
  // at its own speed, so the cut's next move creeps).
  auto cutShortOfFlaw = [&](const std::vector<ReferenceSample>& plan, const RobotState& s,
                            const PlanVerdict& verdict) -> std::vector<ReferenceSample> {
    if (atRest(s) || verdict.failed != PlanTest::kKinematics || !std::isfinite(verdict.failed_at_s)) {
      return {};
    }
    std::vector<ReferenceSample> cut =
        stopShortReference(plan, s, verdict.failed_at_s, check.settings().brake_deceleration_mps2,
                           check.settings().risk_spacing_m);
    if (cut.size() < 2 || travelled(cut) < sup.explore_min_m ||
        !check.check(cut, s.t, s.t + sup.decision_period_s).accepted) {
      return {};
    }
    return cut;
  };
  // A candidate of the planner's repairs and routes may be followed when it passes the plan
  // check, or when its cut short of a kinematic flaw further on does: the repairs' first
  // initialisation is the plan being followed, re-timed, and a slip of 0.37 rad against the
  // limit's 0.35 three seconds ahead used to hand the repair to a bent line round the other
  // side of the obstacle (car_small episode 4).
  auto acceptor = [&](const RobotState& s) {
    return [&check, s, &sup, &cutShortOfFlaw](const std::vector<ReferenceSample>& plan) {
      const PlanVerdict verdict = check.check(plan, s.t, s.t + sup.decision_period_s);
      if (verdict.accepted) return true;
      return !cutShortOfFlaw(plan, s, verdict).empty();
    };
  };

  // The robot follows a fresh plan (repaired, routed or exploring) that passed the plan check
  // at s, or, refused only further on, its cut short of that flaw. false: neither passes (the
  // plan is not followed).
  auto follow = [&](StepRecord& r, const RobotState& s, std::vector<ReferenceSample> plan,
                    StepStatus status) {
    PlanVerdict verdict = check.check(plan, s.t, s.t + sup.decision_period_s);
    if (!verdict.accepted) {
      std::vector<ReferenceSample> cut = cutShortOfFlaw(plan, s, verdict);
      if (cut.empty()) return false;
      r.update.note += (r.update.note.empty() ? "" : "; ") + verdict.reason + "; stops short at " +
                       formatPoint(cut.back().q.head<2>());
      plan = std::move(cut);
      verdict = check.check(plan, s.t, s.t + sup.decision_period_s);
    }
    r.executed_plan_risk = verdict.max_risk_execution;
    r.update.plan = std::move(plan);
    r.update.replanned = true;
    r.status = status;
    executing = r.update.plan;
    hold_count = 0;
    retreated_m = 0.0;
    return true;
  };

  // The route optimised by the planner from s at speed_mps (≤ 0: nominal); followed with
  // `status` when its plan is usable and passes the check. false: nothing to follow.
  auto followBeliefRoute = [&](StepRecord& r, const RobotState& s, const BeliefRoute& route,
                               double speed_mps, StepStatus status) -> bool {
    const bool to_goal = route.kind == BeliefRoute::Kind::kToGoal;
    PlanUpdate routed = planner.followRoute(s, route.waypoints, to_goal, speed_mps, acceptor(s));
    r.update.planning_time_s += routed.planning_time_s;
    r.update.solver_iterations += routed.solver_iterations;
    r.update.note += "; " + routed.note;
    if (!routed.plan_usable || routed.plan.empty()) return false;
    return follow(r, s, std::move(routed.plan), status);
  };

  // At rest (or retreating) and nothing passes: the belief's own route to the goal, or a
  // short move toward the edge of its safe set; the mission ends when neither exists.
  // false: decided (the mission ended or the robot explores); true: hold or retreat. The
  // route searched is left in *searched for the retreat's end.
  auto exploreOrEnd = [&](StepRecord& r, const RobotState& s, BeliefRoute* searched) -> bool {
    BeliefRoute& route = *searched;
    route = beliefRoute(world, check.risk() ? *check.risk() : risk_for_metrics, alpha,
                        robot.boundingRadius(), position(s), settings.goal, sup);
    if (route.kind == BeliefRoute::Kind::kNoProgress) {
      r.status = StepStatus::kInfeasible;
      result.metrics.verdict_reason = route.reason;
      finished = true;
      return false;
    }
    if (route.kind != BeliefRoute::Kind::kUnknown) {
      if (route.length_m < best_route_m - sup.explore_min_m) {
        best_route_m = route.length_m;
        best_route_t = s.t;
      } else if (s.t - best_route_t > sup.stall_time_s) {
        r.status = StepStatus::kInfeasible;
        result.metrics.verdict_reason =
            "no safe progress: for " + formatNumber(sup.stall_time_s) +
            " s the belief's route to the goal did not get shorter by " +
            formatNumber(sup.explore_min_m) + " m";
        finished = true;
        return false;
      }
    }
    // No path under α by the belief: a slow move toward its safe set's frontier. (With a path,
    // the robot holds and retreats for the planner's repairs: following the grid route at
    // speed rode the α contour in the measured campaigns.)
    if (route.kind == BeliefRoute::Kind::kExplore &&
        followBeliefRoute(r, s, route, sup.explore_speed_mps, StepStatus::kExploring)) {
      return false;
    }
    return true;
  };

  // Decides what the robot does after the proposal made at state s; fills the record.
  auto decide = [&](StepRecord& r, const RobotState& s, StepStatus previous) {
    const bool moving_on = followsPlan(previous);
    // Stopping short of a flaw further on (cutShortOfFlaw): the proposal's own route, the next
    // move the plan's own. false: no cut passes, and the ladder goes on.
    auto stopShort = [&](StepRecord& rec, const RobotState& now, const PlanVerdict& verdict) {
      std::vector<ReferenceSample> cut = cutShortOfFlaw(rec.update.plan, now, verdict);
      if (cut.empty()) return false;
      rec.update.note = verdict.reason + "; stops short at " + formatPoint(cut.back().q.head<2>());
      return follow(rec, now, std::move(cut), StepStatus::kRepaired);
    };
    // The planner's own proof that the mission cannot go on (cautious mode, at rest).
    auto endsMission = [&](const PlanUpdate& u) {
      if (u.infeasible.empty()) return false;
      r.status = StepStatus::kInfeasible;
      result.metrics.verdict_reason = u.infeasible;
      finished = true;
      return true;
    };
    if (endsMission(r.update)) return;
    if (moving_on && !r.update.plan.empty()) {
      const PlanVerdict verdict =
          check.check(r.update.plan, s.t, std::min(planner.nextMoveEndTime(s), r.update.plan.back().t));
      if (verdict.accepted) {
        r.status = StepStatus::kAccepted;
        // A long unbroken run of accepted plans is progress the fallbacks need not prove.
        if (previous != StepStatus::kAccepted) following_since = s.t;
        if (s.t - following_since >= sup.progress_reset_s) {
          best_route_m = std::numeric_limits<double>::infinity();
          best_route_t = s.t;
        }
        r.executed_plan_risk = verdict.max_risk_execution;
        executing = r.update.plan;
        return;
      }
      r.rejected_by = verdict.failed;
      r.rejection = verdict.reason;
      // A kinematic flaw further on is the next replan's to smooth: the next move is kept.
      if (stopShort(r, s, verdict)) return;
      // Slower on the same path before any repair: the execution span shrinks with the speed
      // (v·T + v²/2a), so a next move refused at full speed may pass at a fraction of it.
      if (sup.slow_down && (verdict.failed == PlanTest::kRiskExecution ||
                            verdict.failed == PlanTest::kKinematics)) {
        for (const double rate : {0.5, 0.25}) {
          std::vector<ReferenceSample> slowed = slowedReference(r.update.plan, s.t, rate);
          if (check.check(slowed, s.t, s.t + sup.decision_period_s).accepted) {
            r.update.note = r.rejection + "; slowed to " + formatNumber(100.0 * rate) + " %";
            follow(r, s, std::move(slowed), StepStatus::kRepaired);
            return;
          }
        }
      }
    } else if (moving_on) {
      r.rejected_by = PlanTest::kMalformed;
      r.rejection = r.update.note.empty() ? "the planner returned no plan" : r.update.note;
    }
    // Repair from here.
    PlanUpdate repaired = planner.repair(s, acceptor(s));
    r.update.planning_time_s += repaired.planning_time_s;
    r.update.solver_iterations += repaired.solver_iterations;
    if (repaired.global_search) r.update.global_search = repaired.global_search;
    if (repaired.certified) r.update.certified = repaired.certified;
    if (endsMission(repaired)) return;
    if (repaired.plan_usable && !repaired.plan.empty()) {
      r.update.note = repaired.note;
      if (follow(r, s, std::move(repaired.plan), StepStatus::kRepaired)) return;
    }
    r.update.note = r.rejection.empty() ? repaired.note : r.rejection + "; " + repaired.note;
    const bool at_rest = atRest(s);
    // The robot got here moving (on a plan, or braking from an earlier stop): a retreat goes
    // back from here.
    const bool came_moving = moving_on || previous == StepStatus::kStopped;
    if (came_moving) retreat_from = result.executed.size() - 1;
    // A stop or a hold brakes along the reference being followed (the proposal if none yet).
    const double a_brake = check.settings().brake_deceleration_mps2;
    auto brakingPath = [&]() -> const std::vector<ReferenceSample>& {
      return executing.empty() ? r.update.plan : executing;
    };
    // Not at rest yet: brake (on) at a_brake. A hold here would ask the robot to stop at once,
    // faster than robot.max_deceleration allows (the tracker would follow it).
    if (came_moving && !at_rest) {
      r.status = StepStatus::kStopped;
      executing = brakingReference(brakingPath(), s, a_brake);
      return;
    }
    BeliefRoute route;  // kUnknown unless exploreOrEnd searched
    if (sup.explore_belief && !exploreOrEnd(r, s, &route)) return;
    if (hold_count < sup.hold_decisions &&
        (previous != StepStatus::kRetreating)) {
      ++hold_count;
      r.status = StepStatus::kHolding;
      executing = holdReference(brakingPath(), s, s.t + sup.decision_period_s, a_brake);
      return;
    }
    // The hold is over and the belief still has a route to the goal (a loop the local repairs
    // do not find): the route, optimised, if its plan passes the check — before retreating,
    // which only helps where the robot is boxed in. The safety monitor re-checks it at every
    // reading like any followed plan.
    if (route.kind == BeliefRoute::Kind::kToGoal &&
        followBeliefRoute(r, s, route, 0.0, StepStatus::kRepaired)) {
      return;
    }
    if (retreated_m >= sup.max_retreat_m || retreat_from == 0) {
      r.status = StepStatus::kInfeasible;
      result.metrics.verdict_reason =
          "no plan under alpha passes the plan check from anywhere the robot retreated to";
      finished = true;
      return;
    }
    std::size_t reached = retreat_from;
    executing = retreatReference(result.executed, retreat_from, s, sup.retreat_step_m,
                                 sup.retreat_speed_mps, &reached);
    retreated_m += travelled(executing);
    retreat_from = reached;
    r.status = StepStatus::kRetreating;
  };
  auto makeRecord = [&](int step, const RobotState& s, PlanUpdate update, double tracking_error) {
    StepRecord r;
    r.step = step;
    r.state = s;
    r.num_samples = gp->numSamples();
    r.true_hazard = hazard.value(position(s));
    r.tracking_error_m = tracking_error;
    r.update = std::move(update);
    return r;
  };
  auto push = [&](StepRecord r) {
    r.max_plan_risk = executing.empty() ? 0.0 : maxPlanRisk(risk_for_metrics, executing, r.state.t);
    r.executing = executing;
    result.steps.push_back(std::move(r));
    if (progress) progress(result.steps.back());
  };

  takeSample(start, 0);
  {
    StepRecord first = makeRecord(0, start, planner.start(start), 0.0);
    decide(first, start, StepStatus::kAccepted);
    push(std::move(first));
  }

  double distance_since_sample = 0.0;
  for (int step = 1; step <= settings.max_steps && !finished; ++step) {
    const RobotState now = simulator.state();
    if (atGoal(now)) {
      result.metrics.verdict = "goal";
      break;
    }
    if (now.t >= mission_end - 1e-9) {
      result.metrics.verdict = "time_limit";
      break;
    }
    const StepStatus previous = result.steps.back().status;
    const bool following = followsPlan(previous);
    if (following && now.t >= executing.back().t - 1e-9) {
      // The plan is finished short of the goal (position, heading or speed): a final approach.
      StepRecord r = makeRecord(step, now, PlanUpdate{}, 0.0);
      decide(r, now, StepStatus::kHolding);
      push(std::move(r));
      // Nothing to approach with: fall through and hold for one decision period (time must
      // advance); anything else is decided and runs from the next iteration.
      if (result.steps.back().status != StepStatus::kHolding) continue;
    }
    const bool follow_now = followsPlan(result.steps.back().status);
    const double planner_end = follow_now ? planner.nextMoveEndTime(now) : 0.0;
    double t_end = follow_now ? std::min(planner_end, executing.back().t)
                              : now.t + sup.decision_period_s;
    t_end = std::min(t_end, mission_end);
    if (!(t_end > now.t + 1e-9)) t_end = now.t + sup.decision_period_s;

    const std::vector<ReferenceSample> tracked = executing;
    // The safety monitor (docs/math.md#plan-check): after each reading taken while the robot
    // follows a plan, the rest of this move plus the stopping distance is checked again on the
    // updated belief; a refusal ends the move there and the supervisor decides at once, instead
    // of at the move's end, up to v·T later, when braking may no longer stop short of the rise.
    const bool monitor = sup.safety_monitor && follow_now && check.risk() != nullptr;
    std::string interrupt;  // the monitor's reason to end this move early
    simulator.track(tracked, t_end, [&](const RobotState& s) {
      distance_since_sample += (position(s) - position(result.executed.back())).norm();
      result.executed.push_back(s);
      if (settings.sample_spacing_m > 0.0 && distance_since_sample >= settings.sample_spacing_m) {
        takeSample(s, step);
        distance_since_sample = 0.0;
        if (monitor && s.t < t_end - 1e-9) {
          const PlanVerdict verdict = check.checkExecutionRisk(tracked, s.t, t_end);
          if (verdict.failed == PlanTest::kRiskExecution) {
            interrupt = verdict.reason;
            return false;
          }
        }
      }
      return true;
    });
    const RobotState reached = simulator.state();
    if (settings.sample_spacing_m == 0.0) takeSample(reached, step);
    const double tracking_error =
        (position(reached) - sampleReference(tracked, reached.t).q.head<2>()).norm();
    const StepStatus before = result.steps.back().status;
    const bool moved_on_plan = followsPlan(before);
    PlanUpdate proposal;
    if (moved_on_plan && interrupt.empty() && std::abs(reached.t - planner_end) < 1e-6) {
      proposal = planner.update(reached);
    } else if (moved_on_plan) {
      // Cut short by the monitor or the mission's end: nothing new proposed, the plan being
      // followed is decided on again from here.
      proposal.plan = executing;
      if (!interrupt.empty()) proposal.note = "safety monitor: " + interrupt;
    }
    StepRecord r = makeRecord(step, reached, std::move(proposal), tracking_error);
    r.interrupted = !interrupt.empty();
    decide(r, reached, before);
    push(std::move(r));
  }

  std::string verdict = std::move(result.metrics.verdict);
  std::string verdict_reason = std::move(result.metrics.verdict_reason);
  EpisodeMetrics& m = result.metrics;
  m = measureExecutedPath(world, robot, hazard, alpha, result.executed, settings.density_m);
  m.verdict = std::move(verdict);
  m.verdict_reason = std::move(verdict_reason);
  const RobotState& last = result.executed.back();
  m.final_goal_distance_m = (position(last) - settings.goal).norm();
  m.goal_reached = atGoal(last);
  if (m.goal_reached) m.verdict = "goal";
  if (finished) {
    m.infeasible = true;
    m.verdict = "infeasible";
  }
  if (m.verdict.empty()) m.verdict = "step_limit";
  m.time_to_goal_s = m.goal_reached ? last.t - start.t : -1.0;
  m.steps = static_cast<int>(result.steps.size()) - 1;
  m.num_samples = gp->numSamples();
  std::vector<double> replan_ms;
  std::vector<double> search_ms;
  for (const StepRecord& r : result.steps) {
    if (r.update.global_search) search_ms.push_back(1e3 * r.update.global_search->time_s);
    m.max_tracking_error_m = std::max(m.max_tracking_error_m, r.tracking_error_m);
    m.max_executed_plan_risk = std::max(m.max_executed_plan_risk, r.executed_plan_risk);
    if (r.update.replan_trigger) ++m.triggers;
    if (r.step == 0) continue;  // the first plan is a batch solve, not a replan
    if (r.update.replanned) {
      ++m.replans;
      replan_ms.push_back(1e3 * r.update.planning_time_s);
    }
    if (r.rejected_by != PlanTest::kNone) ++m.failed_replans;
    if (r.interrupted) ++m.interrupts;
    switch (r.status) {
      case StepStatus::kAccepted: ++m.accepted; break;
      case StepStatus::kRepaired: ++m.repaired; break;
      case StepStatus::kStopped: ++m.stopped; break;
      case StepStatus::kHolding: ++m.holding; break;
      case StepStatus::kRetreating: ++m.retreating; break;
      case StepStatus::kExploring: ++m.exploring; break;
      default: break;
    }
  }
  m.planning_time_median_ms = percentile(replan_ms, 0.5);
  m.planning_time_p95_ms = percentile(replan_ms, 0.95);
  m.planning_time_max_ms = replan_ms.empty() ? 0.0 : *std::max_element(replan_ms.begin(), replan_ms.end());
  m.global_searches = static_cast<int>(search_ms.size());
  m.global_search_median_ms = percentile(search_ms, 0.5);
  m.global_search_p95_ms = percentile(search_ms, 0.95);
  m.global_search_max_ms = search_ms.empty() ? 0.0 : *std::max_element(search_ms.begin(), search_ms.end());
  return result;
}

}  // namespace riskplan
