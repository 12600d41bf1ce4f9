#include "riskplan/sim/episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "riskplan/core/collision_checker.h"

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

EpisodeResult runEpisode(const World& world, const RobotModel& robot, const HazardField& hazard,
                         const RobotState& start, const EpisodeSettings& settings,
                         const std::shared_ptr<GaussianProcess>& gp,
                         const RiskCost& risk_for_metrics, double alpha, OnlinePlanner& planner,
                         const EpisodeProgress& progress) {
  if (!gp) throw std::invalid_argument("runEpisode: null GP");
  if (settings.sample_spacing_m < 0.0) {
    throw std::invalid_argument("runEpisode: sample spacing must be non-negative");
  }
  EpisodeResult result;
  HazardSensor sensor(hazard, settings.sensor_noise_variance, settings.seed);
  RobotSimulator simulator(robot.type(), settings.simulator);
  simulator.reset(start);
  result.executed.push_back(start);

  auto takeSample = [&](const RobotState& s, int step) {
    const Eigen::Vector2d p = position(s);
    const double z = sensor.measure(p);
    if (!std::isfinite(z)) {
      throw std::runtime_error("hazard sensor returned a non-finite reading at (" +
                               std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                               ") in step " + std::to_string(step));
    }
    gp->addSample(p, z);
    result.samples.push_back({step, p, z});
    if (settings.gp_fit_period > 0 && gp->numSamples() >= 2 &&
        gp->numSamples() % static_cast<std::size_t>(settings.gp_fit_period) == 0) {
      gp->fitHyperparameters();
    }
  };

  auto record = [&](int step, const RobotState& s, PlanUpdate update, double tracking_error) {
    StepRecord r;
    r.step = step;
    r.state = s;
    r.num_samples = gp->numSamples();
    r.true_hazard = hazard.value(position(s));
    r.max_plan_risk = maxPlanRisk(risk_for_metrics, update.plan, s.t);
    r.tracking_error_m = tracking_error;
    r.update = std::move(update);
    result.steps.push_back(std::move(r));
    if (progress) progress(result.steps.back());
  };

  takeSample(start, 0);
  record(0, start, planner.start(start), 0.0);

  double distance_since_sample = 0.0;
  for (int step = 1; step <= settings.max_steps; ++step) {
    const std::vector<ReferenceSample>& plan = result.steps.back().update.plan;
    if (plan.empty()) break;
    const RobotState& now = simulator.state();
    if (now.t >= plan.back().t - 1e-9) break;  // the plan is finished
    const double t_end = std::min(planner.nextMoveEndTime(now), plan.back().t);
    if (!(t_end > now.t)) break;

    const std::vector<RobotState> visited = simulator.track(plan, t_end);
    for (const RobotState& s : visited) {
      distance_since_sample += (position(s) - position(result.executed.back())).norm();
      result.executed.push_back(s);
      if (settings.sample_spacing_m > 0.0 && distance_since_sample >= settings.sample_spacing_m) {
        takeSample(s, step);
        distance_since_sample = 0.0;
      }
    }
    const RobotState& reached = simulator.state();
    if (settings.sample_spacing_m == 0.0) takeSample(reached, step);
    const double tracking_error =
        (position(reached) - sampleReference(plan, reached.t).q.head<2>()).norm();
    record(step, reached, planner.update(reached), tracking_error);
  }

  EpisodeMetrics& m = result.metrics;
  m = measureExecutedPath(world, robot, hazard, alpha, result.executed, settings.density_m);
  const RobotState& last = result.executed.back();
  m.final_goal_distance_m = (position(last) - settings.goal).norm();
  m.goal_reached = m.final_goal_distance_m <= settings.goal_tolerance_m;
  m.time_to_goal_s = m.goal_reached ? last.t - start.t : -1.0;
  m.steps = static_cast<int>(result.steps.size()) - 1;
  m.num_samples = gp->numSamples();
  std::vector<double> replan_ms;
  for (const StepRecord& r : result.steps) {
    m.max_tracking_error_m = std::max(m.max_tracking_error_m, r.tracking_error_m);
    if (r.update.triggered) ++m.triggers;
    if (r.step == 0) continue;  // the first plan is a batch solve, not a replan
    if (r.update.replanned) {
      ++m.replans;
      replan_ms.push_back(1e3 * r.update.planning_time_s);
    }
    if (!r.update.plan_usable || !r.update.note.empty()) ++m.failed_replans;
  }
  m.planning_time_median_ms = percentile(replan_ms, 0.5);
  m.planning_time_p95_ms = percentile(replan_ms, 0.95);
  m.planning_time_max_ms = replan_ms.empty() ? 0.0 : *std::max_element(replan_ms.begin(), replan_ms.end());
  return result;
}

}  // namespace riskplan
