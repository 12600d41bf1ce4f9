// scenarioYaml: a Scenario written back as a scenario file that loadScenario reads to the same
// struct (every value explicit, numbers in their shortest exact form).

#include <filesystem>
#include <sstream>

#include "riskplan/core/format.h"
#include "riskplan/scenario/scenario.h"  // also the gp parameter structs and toString(RiskMetricKind)

namespace riskplan {

namespace {

// A YAML double-quoted scalar.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string number(double value) { return formatNumber(value); }

std::string point(const Eigen::Vector2d& p) { return "[" + number(p.x()) + ", " + number(p.y()) + "]"; }

std::string flag(bool value) { return value ? "true" : "false"; }

void writePose(std::ostream& out, const char* key, const ScenarioPose& pose, bool car,
               const double* heading_tolerance) {
  out << key << ":\n  position: " << point(pose.position) << "\n";
  if (car) out << "  heading: " << number(pose.heading_rad) << "\n";
  if (car && heading_tolerance) out << "  heading_tolerance: " << number(*heading_tolerance) << "\n";
}

}  // namespace

std::string scenarioYaml(const Scenario& s, const std::string& header) {
  namespace fs = std::filesystem;
  std::ostringstream out;
  std::istringstream comment(header);
  for (std::string line; std::getline(comment, line);) out << "# " << line << "\n";
  const bool car = s.robot.type == RobotType::kCar;
  out << "name: " << quoted(s.name) << "\n";
  out << "description: " << quoted(s.description) << "\n";
  out << "seed: " << s.seed << "\n";
  out << "world:\n  min: " << point(s.world.bounds.min) << "\n  max: " << point(s.world.bounds.max)
      << "\n";
  if (s.map.map_server.empty()) {
    out << "  resolution: " << number(s.world.resolution) << "\n";
    const ObstacleSet& o = s.map.obstacles;
    out << "map:\n  circles: [";
    for (std::size_t i = 0; i < o.circles.size(); ++i) {
      out << (i ? ", " : "") << "{centre: " << point(o.circles[i].centre)
          << ", radius: " << number(o.circles[i].radius) << "}";
    }
    out << "]\n  rectangles: [";
    for (std::size_t i = 0; i < o.rectangles.size(); ++i) {
      out << (i ? ", " : "") << "{centre: " << point(o.rectangles[i].centre)
          << ", size: " << point(o.rectangles[i].size) << ", yaw: " << number(o.rectangles[i].yaw_rad)
          << "}";
    }
    out << "]\n  polygons: [";
    for (std::size_t i = 0; i < o.polygons.size(); ++i) {
      out << (i ? ", " : "") << "{vertices: [";
      for (std::size_t j = 0; j < o.polygons[i].vertices.size(); ++j) {
        out << (j ? ", " : "") << point(o.polygons[i].vertices[j]);
      }
      out << "]}";
    }
    out << "]\n";
  } else {
    // Absolute: the file may be written anywhere.
    out << "map:\n  map_server: " << quoted(fs::absolute(s.map.map_server).lexically_normal().string())
        << "\n";
  }
  out << "robot:\n  type: " << toString(s.robot.type) << "\n  spheres: [";
  for (std::size_t i = 0; i < s.robot.spheres.size(); ++i) {
    out << (i ? ", " : "") << "{radius: " << number(s.robot.spheres[i].radius)
        << ", offset: " << point(s.robot.spheres[i].offset) << "}";
  }
  out << "]\n";
  if (s.robot.max_speed_mps) out << "  max_speed: " << number(*s.robot.max_speed_mps) << "\n";
  if (s.robot.nominal_speed_mps) {
    out << "  nominal_speed: " << number(*s.robot.nominal_speed_mps) << "\n";
  }
  out << "  max_turn_rate: " << number(s.robot.max_turn_rate_radps) << "\n";
  out << "  max_deceleration: " << number(s.robot.max_deceleration_mps2) << "\n";
  writePose(out, "start", s.start, car, nullptr);
  writePose(out, "goal", s.goal, car, &s.goal_heading_tolerance);
  out << "goal_tolerance: " << number(s.goal_tolerance) << "\n";
  out << "duration: " << number(s.duration_s) << "\n";
  if (s.mission_time_limit_s) out << "mission_time_limit: " << number(*s.mission_time_limit_s) << "\n";
  out << "hazard:\n  sources: [";
  for (std::size_t i = 0; i < s.hazard_sources.size(); ++i) {
    const HazardSource& h = s.hazard_sources[i];
    out << (i ? ",\n            " : "") << "{gain: " << number(h.gain) << ", centre: " << point(h.centre)
        << ", width: [" << number(h.width_x) << ", " << number(h.width_y)
        << "], phase: " << number(h.phase) << ", orbit_radius: " << number(h.orbit_radius) << "}";
  }
  out << "]\n";
  if (s.hazard_prior_sample) {
    const PriorSampleHazard& prior = *s.hazard_prior_sample;
    out << "  prior_sample: {signal_variance: " << number(prior.signal_variance)
        << ", length_scale: " << number(prior.length_scale) << ", features: " << prior.features
        << ", seed: " << prior.seed << "}\n";
  }
  out << "sensor:\n  noise_variance: " << number(s.sensor.noise_variance)
      << "\n  spacing: " << number(s.sensor.spacing) << "\n";
  const GpHyperparameters& gp = s.gp.hyperparameters;
  out << "gp:\n  signal_variance: " << number(gp.signal_variance)
      << "\n  length_scale: " << number(gp.length_scale)
      << "\n  noise_variance: " << number(gp.noise_variance)
      << "\n  fit_period: " << s.gp.fit_period << "\n";
  const ScenarioRisk& r = s.risk;
  out << "risk:\n  enabled: " << flag(r.enabled) << "\n  metric: " << toString(r.cost.metric)
      << "\n  beta: " << number(r.cost.beta) << "\n  alpha: " << number(r.cost.alpha)
      << "\n  gamma: " << number(r.cost.gamma) << "\n  gradient: "
      << (r.cost.gradient_form == RiskGradientForm::kExact ? "exact" : "conservative")
      << "\n  sigma: " << number(r.sigma) << "\n";
  if (r.alpha_plan) out << "  alpha_plan: " << number(*r.alpha_plan) << "\n";
  out << "  check: " << (r.check_whole_plan ? "whole_plan" : "execution") << "\n";
  out << "  forecast_bias_window: " << r.forecast_bias_window << "\n";
  out << "  growth_forecast_floor: " << number(r.growth_forecast_floor) << "\n";
  out << "  stop_evidence: " << number(r.stop_evidence) << "\n";
  out << "  mode: " << (r.cautious ? "cautious" : "optimistic") << "\n";
  const Igpmp2Settings& g = s.planner.igpmp2;
  const BitStarSettings& b = s.planner.bitstar;
  out << "planner:\n  type: " << toString(s.planner.type)
      << "\n  igpmp2:\n    intervals: " << g.intervals << "\n    qc: " << number(g.qc)
      << "\n    obstacle_sigma: " << number(g.obstacle_sigma)
      << "\n    obstacle_epsilon: " << number(g.obstacle_epsilon)
      << "\n    interpolation_points: " << g.interpolation_points
      << "\n    nonholonomic_sigma: " << number(g.nonholonomic_sigma)
      << "\n    velocity_sigma: " << number(g.velocity_sigma)
      << "\n    max_iterations: " << g.max_iterations << "\n    linear_solver: "
      << (g.linear_solver == ceres::DENSE_QR ? "dense_qr" : "sparse_normal_cholesky");
  if (g.replan_budget_s) out << "\n    replan_budget_s: " << number(*g.replan_budget_s);
  out << "\n  bitstar:\n    budget_s: " << number(b.budget_s)
      << "\n    max_iterations: " << b.max_iterations
      << "\n    edge_resolution: " << number(b.edge_resolution)
      << "\n    trigger_beta: " << number(b.trigger_beta)
      << "\n    samples_per_batch: " << b.samples_per_batch << "\n";
  const HybridSettings& h = s.planner.hybrid;
  out << "  hybrid:\n    candidates: " << h.candidates
      << "\n    resolution: " << number(h.resolution)
      << "\n    time_budget_s: " << number(h.time_budget_s) << "\n    margin: " << number(h.margin)
      << "\n    period: " << h.period << "\n    switch_ratio: " << number(h.switch_ratio) << "\n";
  out << "outputs:\n  snapshots: ";
  if (s.outputs.snapshot_steps.empty()) {
    out << s.outputs.snapshot_count;
  } else {
    out << "[";
    for (std::size_t i = 0; i < s.outputs.snapshot_steps.size(); ++i) {
      out << (i ? ", " : "") << s.outputs.snapshot_steps[i];
    }
    out << "]";
  }
  out << "\n  animation: " << flag(s.outputs.animation)
      << "\n  field_resolution: " << number(s.outputs.field_resolution) << "\n";
  out << "expect:\n  max_hazard: " << number(s.expect.max_hazard)
      << "\n  risk_matters: " << flag(s.expect.risk_matters) << "\n";
  return out.str();
}

}  // namespace riskplan
