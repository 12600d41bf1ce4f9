// Scenario files → the Scenario struct: structure only (known keys, no duplicates, types,
// vector lengths, finite numbers), with every key path's location recorded; the value checks
// (scenario_check.cpp) then run on the struct alone, so a scenario built in code gets the same
// checks.
//
// Decisions:
// - The strict reading (unknown/duplicate keys, quoted numbers, missing keys at their parent's
//   line) is yaml_reader.h's, shared with the campaign and map_server loaders.
// - The map_server map is loaded here rather than in buildWorld: its extent is the default
//   for the world bounds, every file error then carries the line of map.map_server, and
//   buildWorld does no I/O.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "riskplan/core/format.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/scenario_sections.h"
#include "riskplan/scenario/text_input.h"
#include "riskplan/scenario/yaml_reader.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

using Section = YamlSection;

class Parser : public YamlReader {
 public:
  explicit Parser(Scenario* scenario)
      : YamlReader(scenario->file, &scenario->locations), scenario_(*scenario) {}

  void parseRoot(const YAML::Node& root, const fs::path& directory);

 private:
  void parseMap(const Section& root, const fs::path& directory);
  void parseWorld(const Section& root);
  void parseRobot(const Section& root);
  void parsePose(const Section& root, const std::string& key, ScenarioPose* pose);
  void parseHazard(const Section& root);
  void parseGp(const Section& root);
  void parseRisk(const Section& root);
  void parsePlanner(const Section& root);
  void parseOutputs(const Section& root);
  void parseExpect(const Section& root);

  Scenario& scenario_;
};

void Parser::parseRoot(const YAML::Node& root, const fs::path& directory) {
  record("", root);
  const Section top = section(
      root, "",
      {"name", "description", "seed", "world", "map", "robot", "start", "goal", "goal_tolerance",
       "duration", "mission_time_limit", "hazard", "sensor", "gp", "risk", "planner", "outputs", "expect"});
  if (!top.read("name", &scenario_.name)) {
    scenario_.name = fs::path(scenario_.file).stem().string();
  }
  top.read("description", &scenario_.description);
  top.read("seed", &scenario_.seed);
  parseRobot(top);  // before start/goal: whether a heading is allowed depends on the type
  parseMap(top, directory);
  parseWorld(top);  // after map: a map_server map supplies the default bounds
  parsePose(top, "start", &scenario_.start);
  parsePose(top, "goal", &scenario_.goal);
  top.read("goal_tolerance", &scenario_.goal_tolerance);
  top.read("duration", &scenario_.duration_s);
  double mission_time_limit = 0.0;
  if (top.read("mission_time_limit", &mission_time_limit)) {
    scenario_.mission_time_limit_s = mission_time_limit;
  }
  parseHazard(top);
  if (top.has("sensor")) {
    const Section sensor = section(top.get("sensor"), "sensor", {"noise_variance", "spacing"});
    sensor.read("noise_variance", &scenario_.sensor.noise_variance);
    sensor.read("spacing", &scenario_.sensor.spacing);
  }
  parseGp(top);  // after sensor: the GP noise defaults to the sensor's
  if (scenario_.hazard_prior_sample) {  // after gp: a prior sample defaults to the GP's prior
    PriorSampleHazard& prior = *scenario_.hazard_prior_sample;
    if (std::isnan(prior.signal_variance)) prior.signal_variance = scenario_.gp.hyperparameters.signal_variance;
    if (std::isnan(prior.length_scale)) prior.length_scale = scenario_.gp.hyperparameters.length_scale;
  }
  parseRisk(top);
  parsePlanner(top);  // after risk: trigger_beta defaults to beta / 5
  parseOutputs(top);
  parseExpect(top);  // after risk: max_hazard defaults to alpha
}

void Parser::parseMap(const Section& root, const fs::path& directory) {
  ScenarioMap& map = scenario_.map;
  if (!root.has("map")) return;
  const Section section_map =
      section(root.get("map"), "map", {"circles", "rectangles", "polygons", "map_server"});
  if (section_map.has("map_server")) {
    for (const char* primitive : {"circles", "rectangles", "polygons"}) {
      if (section_map.has(primitive)) {
        fail(section_map.path(primitive),
             "cannot be combined with map.map_server (a map is either primitives or a "
             "map_server map)");
      }
    }
    const std::string key = section_map.path("map_server");
    std::string written;
    section_map.read("map_server", &written);
    if (written.empty()) fail(key, "must name a map_server YAML file");
    const fs::path resolved = fs::path(written).is_absolute()
                                  ? fs::path(written)
                                  : (directory / written).lexically_normal();
    map.map_server = resolved.string();
    std::error_code error;
    // Only absence is "not found"; a directory or device is for the loader's reader to name.
    if (!fs::exists(resolved, error)) {
      fail(key, "map file not found: " + map.map_server);
    }
    try {
      map.grid = loadMapServerMap(map.map_server);
    } catch (const std::exception& e) {
      fail(key, std::string("cannot load the map: ") + e.what());
    }
    return;
  }
  if (section_map.has("circles")) {
    const std::string path = section_map.path("circles");
    const std::vector<YAML::Node> items = list(section_map.get("circles"), path);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = section(items[i], elementPath(path, i), {"centre", "radius"});
      CircleObstacle circle;
      item.readRequired("centre", &circle.centre);
      item.readRequired("radius", &circle.radius);
      map.obstacles.circles.push_back(circle);
    }
  }
  if (section_map.has("rectangles")) {
    const std::string path = section_map.path("rectangles");
    const std::vector<YAML::Node> items = list(section_map.get("rectangles"), path);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = section(items[i], elementPath(path, i), {"centre", "size", "yaw"});
      RectangleObstacle rectangle;
      item.readRequired("centre", &rectangle.centre);
      item.readRequired("size", &rectangle.size);
      item.read("yaw", &rectangle.yaw_rad);
      map.obstacles.rectangles.push_back(rectangle);
    }
  }
  if (section_map.has("polygons")) {
    const std::string path = section_map.path("polygons");
    const std::vector<YAML::Node> items = list(section_map.get("polygons"), path);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = section(items[i], elementPath(path, i), {"vertices"});
      const std::string vertices_path = item.path("vertices");
      PolygonObstacle polygon;
      const std::vector<YAML::Node> vertices = list(item.require("vertices"), vertices_path);
      for (std::size_t k = 0; k < vertices.size(); ++k) {
        Eigen::Vector2d vertex;
        parse(vertices[k], elementPath(vertices_path, k), &vertex);
        polygon.vertices.push_back(vertex);
      }
      map.obstacles.polygons.push_back(polygon);
    }
  }
}

void Parser::parseWorld(const Section& root) {
  ScenarioWorld& world = scenario_.world;
  const bool from_map = !scenario_.map.map_server.empty();
  if (from_map) {
    const OccupancyGrid& grid = scenario_.map.grid;
    world.resolution = grid.resolution();
    world.bounds.min = grid.origin();
    world.bounds.max =
        grid.origin() + grid.resolution() * Eigen::Vector2d(grid.width(), grid.height());
    if (!root.has("world")) return;
  }
  const Section section_world =
      section(root.require("world", "the world bounds, unless map.map_server gives them"), "world",
              {"min", "max", "resolution"});
  if (from_map) {
    if (section_world.has("resolution")) {
      fail(section_world.path("resolution"),
           "not allowed with map.map_server: the map's own resolution (" +
               formatNumber(world.resolution) + " m) is used");
    }
    section_world.read("min", &world.bounds.min);
    section_world.read("max", &world.bounds.max);
    return;
  }
  section_world.readRequired("min", &world.bounds.min);
  section_world.readRequired("max", &world.bounds.max);
  section_world.read("resolution", &world.resolution);
}

void Parser::parseRobot(const Section& root) {
  if (!root.has("robot")) return;
  ScenarioRobot& robot = scenario_.robot;
  const Section section_robot =
      section(root.get("robot"), "robot",
              {"type", "spheres", "max_speed", "nominal_speed", "max_turn_rate", "max_deceleration"});
  if (section_robot.has("type")) {
    robot.type = parseName(section_robot.get("type"), section_robot.path("type"), parseRobotType);
  }
  if (section_robot.has("spheres")) {
    const std::string path = section_robot.path("spheres");
    robot.spheres.clear();
    const std::vector<YAML::Node> items = list(section_robot.get("spheres"), path);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = section(items[i], elementPath(path, i), {"radius", "offset"});
      BodySphere sphere;
      item.read("radius", &sphere.radius);
      item.read("offset", &sphere.offset);
      robot.spheres.push_back(sphere);
    }
  }
  double max_speed = 0.0;
  if (section_robot.read("max_speed", &max_speed)) robot.max_speed_mps = max_speed;
  double nominal_speed = 0.0;
  if (section_robot.read("nominal_speed", &nominal_speed)) robot.nominal_speed_mps = nominal_speed;
  section_robot.read("max_turn_rate", &robot.max_turn_rate_radps);
  section_robot.read("max_deceleration", &robot.max_deceleration_mps2);
}

void Parser::parsePose(const Section& root, const std::string& key, ScenarioPose* pose) {
  const Section section_pose =
      section(root.require(key), key,
              key == "goal" ? std::vector<std::string>{"position", "heading", "heading_tolerance"}
                            : std::vector<std::string>{"position", "heading"});
  section_pose.readRequired("position", &pose->position);
  if (section_pose.has("heading") && scenario_.robot.type != RobotType::kCar) {
    fail(section_pose.path("heading"),
         "only a car has a heading (robot.type is " + toString(scenario_.robot.type) + ")");
  }
  section_pose.read("heading", &pose->heading_rad);
  if (section_pose.has("heading_tolerance") && scenario_.robot.type != RobotType::kCar) {
    fail(section_pose.path("heading_tolerance"),
         "only a car has a heading (robot.type is " + toString(scenario_.robot.type) + ")");
  }
  section_pose.read("heading_tolerance", &scenario_.goal_heading_tolerance);
}

void Parser::parseHazard(const Section& root) {
  if (!root.has("hazard")) return;
  const Section hazard = section(root.get("hazard"), "hazard", {"sources", "prior_sample"});
  if (hazard.has("prior_sample")) {
    // Its defaults are the GP's, read later: marked NaN here, filled in parseGp.
    const Section sample = section(hazard.get("prior_sample"), hazard.path("prior_sample"),
                                   {"signal_variance", "length_scale", "features", "seed"});
    PriorSampleHazard prior;
    prior.signal_variance = std::numeric_limits<double>::quiet_NaN();
    prior.length_scale = std::numeric_limits<double>::quiet_NaN();
    sample.read("signal_variance", &prior.signal_variance);
    sample.read("length_scale", &prior.length_scale);
    sample.read("features", &prior.features);
    sample.read("seed", &prior.seed);
    scenario_.hazard_prior_sample = prior;
  }
  if (!hazard.has("sources")) return;
  const std::string path = hazard.path("sources");
  const std::vector<YAML::Node> items = list(hazard.get("sources"), path);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section item = section(items[i], elementPath(path, i),
                                 {"gain", "centre", "width", "phase", "orbit_radius"});
    HazardSource source;
    item.read("gain", &source.gain);
    item.readRequired("centre", &source.centre);
    Eigen::Vector2d width(source.width_x, source.width_y);
    item.read("width", &width);
    source.width_x = width.x();
    source.width_y = width.y();
    item.read("phase", &source.phase);
    item.read("orbit_radius", &source.orbit_radius);
    scenario_.hazard_sources.push_back(source);
  }
}

void Parser::parseGp(const Section& root) {
  GpHyperparameters& hyper = scenario_.gp.hyperparameters;
  hyper.noise_variance = scenario_.sensor.noise_variance;
  if (!root.has("gp")) return;
  const Section gp = section(root.get("gp"), "gp",
                             {"signal_variance", "length_scale", "noise_variance", "fit_period"});
  gp.read("signal_variance", &hyper.signal_variance);
  gp.read("length_scale", &hyper.length_scale);
  gp.read("noise_variance", &hyper.noise_variance);
  gp.read("fit_period", &scenario_.gp.fit_period);
}

void Parser::parseRisk(const Section& root) {
  if (root.has("risk")) readRiskSection(this, root.get("risk"), "risk", &scenario_.risk);
}

void Parser::parsePlanner(const Section& root) {
  // β′ defaults to the library's fraction of β, whatever β the file chose.
  scenario_.planner.bitstar.trigger_beta = kDefaultTriggerBetaFraction * scenario_.risk.cost.beta;
  if (root.has("planner")) {
    readPlannerSection(this, root.get("planner"), "planner", &scenario_.planner);
  }
}

void Parser::parseOutputs(const Section& root) {
  if (!root.has("outputs")) return;
  ScenarioOutputs& outputs = scenario_.outputs;
  const Section section_outputs =
      section(root.get("outputs"), "outputs", {"snapshots", "animation", "field_resolution"});
  if (section_outputs.has("snapshots")) {
    const YAML::Node snapshots = section_outputs.get("snapshots");
    const std::string path = section_outputs.path("snapshots");
    if (snapshots.IsSequence()) {
      outputs.snapshot_count = 0;
      const std::vector<YAML::Node> items = list(snapshots, path);
      for (std::size_t i = 0; i < items.size(); ++i) {
        int step = 0;
        parse(items[i], elementPath(path, i), &step);
        outputs.snapshot_steps.push_back(step);
      }
    } else if (snapshots.IsScalar()) {
      parse(snapshots, path, &outputs.snapshot_count);
    } else {
      fail(path, "expected a count or a list of step indices, got " + describe(snapshots));
    }
  }
  section_outputs.read("animation", &outputs.animation);
  section_outputs.read("field_resolution", &outputs.field_resolution);
}

void Parser::parseExpect(const Section& root) {
  ScenarioExpect& expect = scenario_.expect;
  expect.max_hazard = scenario_.risk.cost.alpha;
  if (!root.has("expect")) return;
  const Section section_expect =
      section(root.get("expect"), "expect", {"max_hazard", "risk_matters"});
  section_expect.read("max_hazard", &expect.max_hazard);
  section_expect.read("risk_matters", &expect.risk_matters);
}

}  // namespace

const std::vector<std::string>& riskSectionKeys() {
  static const std::vector<std::string> keys{"enabled", "metric", "beta",  "alpha", "alpha_plan",
                                             "gamma",   "gradient", "sigma", "check", "mode",
                                             "forecast_bias_window", "growth_forecast_floor",
                                             "stop_evidence"};
  return keys;
}

void readRiskSection(YamlReader* reader, const YAML::Node& node, const std::string& path,
                     ScenarioRisk* out, const std::vector<std::string>& allowed) {
  ScenarioRisk& risk = *out;
  const YamlSection section_risk = reader->section(node, path, allowed);
  section_risk.read("enabled", &risk.enabled);
  if (section_risk.has("metric")) {
    risk.cost.metric =
        reader->parseName(section_risk.get("metric"), section_risk.path("metric"), parseRiskMetricKind);
  }
  section_risk.read("beta", &risk.cost.beta);
  section_risk.read("alpha", &risk.cost.alpha);
  section_risk.read("gamma", &risk.cost.gamma);
  if (section_risk.has("gradient")) {
    risk.cost.gradient_form = reader->choice<RiskGradientForm>(
        section_risk.get("gradient"), section_risk.path("gradient"),
        {{"exact", RiskGradientForm::kExact}, {"conservative", RiskGradientForm::kConservative}});
  }
  section_risk.read("sigma", &risk.sigma);
  double alpha_plan = 0.0;
  if (section_risk.read("alpha_plan", &alpha_plan)) risk.alpha_plan = alpha_plan;
  section_risk.read("forecast_bias_window", &risk.forecast_bias_window);
  section_risk.read("growth_forecast_floor", &risk.growth_forecast_floor);
  section_risk.read("stop_evidence", &risk.stop_evidence);
  if (section_risk.has("check")) {
    risk.check_whole_plan = reader->choice<bool>(section_risk.get("check"), section_risk.path("check"),
                                         {{"whole_plan", true}, {"execution", false}});
  }
  if (section_risk.has("mode")) {
    risk.cautious = reader->choice<bool>(section_risk.get("mode"), section_risk.path("mode"),
                                         {{"optimistic", false}, {"cautious", true}});
  }
}

std::string readPlannerSection(YamlReader* reader, const YAML::Node& node, const std::string& path,
                               ScenarioPlanner* out, const std::vector<std::string>& extra_types) {
  ScenarioPlanner& planner = *out;
  const YamlSection section_planner = reader->section(node, path, {"type", "igpmp2", "bitstar", "hybrid"});
  std::string type;
  if (section_planner.has("type")) {
    // The caller's extra types are accepted and leave planner.type alone (nullopt).
    std::vector<std::pair<std::string, std::optional<PlannerKind>>> kinds{
        {"igpmp2", PlannerKind::kIgpmp2},
        {"bitstar", PlannerKind::kBitStar},
        {"hybrid", PlannerKind::kHybrid}};
    for (const std::string& extra : extra_types) kinds.emplace_back(extra, std::nullopt);
    const std::optional<PlannerKind> kind = reader->choice<std::optional<PlannerKind>>(
        section_planner.get("type"), section_planner.path("type"), kinds);
    if (kind) planner.type = *kind;
    section_planner.read("type", &type);
  }
  if (section_planner.has("igpmp2")) {
    Igpmp2Settings& s = planner.igpmp2;
    const YamlSection igpmp2 = reader->section(
        section_planner.get("igpmp2"), section_planner.path("igpmp2"),
        {"intervals", "qc", "obstacle_sigma", "obstacle_epsilon", "interpolation_points",
         "nonholonomic_sigma", "velocity_sigma", "max_iterations", "linear_solver",
         "replan_budget_s"},
        {{"support_states", "renamed to 'intervals' (it is N, the number of intervals: N + 1 "
                            "support states); write planner.igpmp2.intervals"}});
    igpmp2.read("intervals", &s.intervals);
    igpmp2.read("qc", &s.qc);
    igpmp2.read("obstacle_sigma", &s.obstacle_sigma);
    igpmp2.read("obstacle_epsilon", &s.obstacle_epsilon);
    igpmp2.read("interpolation_points", &s.interpolation_points);
    igpmp2.read("nonholonomic_sigma", &s.nonholonomic_sigma);
    igpmp2.read("velocity_sigma", &s.velocity_sigma);
    igpmp2.read("max_iterations", &s.max_iterations);
    double replan_budget_s = 0.0;
    if (igpmp2.read("replan_budget_s", &replan_budget_s)) s.replan_budget_s = replan_budget_s;
    if (igpmp2.has("linear_solver")) {
      s.linear_solver = reader->choice<ceres::LinearSolverType>(
          igpmp2.get("linear_solver"), igpmp2.path("linear_solver"),
          {{"dense_qr", ceres::DENSE_QR},
           {"sparse_normal_cholesky", ceres::SPARSE_NORMAL_CHOLESKY}});
    }
  }
  if (section_planner.has("bitstar")) {
    BitStarSettings& s = planner.bitstar;
    const YamlSection bitstar = reader->section(
        section_planner.get("bitstar"), section_planner.path("bitstar"),
        {"budget_s", "max_iterations", "edge_resolution", "trigger_beta", "samples_per_batch"});
    bitstar.read("budget_s", &s.budget_s);
    bitstar.read("max_iterations", &s.max_iterations);
    bitstar.read("edge_resolution", &s.edge_resolution);
    bitstar.read("trigger_beta", &s.trigger_beta);
    bitstar.read("samples_per_batch", &s.samples_per_batch);
  }
  if (section_planner.has("hybrid")) {
    HybridSettings& s = planner.hybrid;
    const YamlSection hybrid = reader->section(
        section_planner.get("hybrid"), section_planner.path("hybrid"),
        {"candidates", "resolution", "time_budget_s", "margin", "period", "switch_ratio"});
    hybrid.read("candidates", &s.candidates);
    hybrid.read("resolution", &s.resolution);
    hybrid.read("time_budget_s", &s.time_budget_s);
    hybrid.read("margin", &s.margin);
    hybrid.read("period", &s.period);
    hybrid.read("switch_ratio", &s.switch_ratio);
  }
  return type;
}

Scenario loadScenario(const std::string& path) {
  Scenario scenario;
  scenario.file = path;
  const std::string text = readConfigText(path, "scenario file");
  checkYamlShape(path, text);
  const YAML::Node root =
      loadOneYamlDocument(path, text, "scenario file", "at least start, goal and world");
  Parser(&scenario).parseRoot(root, fs::path(path).parent_path());
  checkScenarioValues(scenario);
  return scenario;
}

}  // namespace riskplan
