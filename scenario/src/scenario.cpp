// Scenario loader, value checks, world construction and start/goal validation.
//
// Decisions:
// - Two passes. The parser checks structure only (known keys, no duplicates, types, vector
//   lengths, finite numbers) and records where every key path was written; the value checks
//   then run on the Scenario struct alone, located through Scenario::locate, so a scenario
//   built in code gets the same checks.
// - yaml-cpp 0.7 gives no mark for a key that is absent, so presence is checked here and a
//   missing key is reported at the line of its parent entry (the root's first key for
//   top-level keys).
// - yaml-cpp keeps duplicate keys in a map (lookups return the first); iterating finds them.
// - A quoted scalar ('1.5', !!str 5) is a string, not a number or boolean: YAML says so, and
//   accepting it would hide a type error.
// - The map_server map is loaded here rather than in buildWorld: its extent is the default
//   for the world bounds, every file error then carries the line of map.map_server, and
//   buildWorld does no I/O.

#include "riskplan/scenario/scenario.h"

#include "riskplan/core/format.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "riskplan/core/collision_checker.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/scenario/text_input.h"
#include "riskplan/scenario/yaml_document.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

// Grids (the SDF grid, the figure grid) larger than this are refused rather than allocated.
constexpr double kMaxCellsPerSide = 20000.0;
constexpr double kMaxCells = 2.5e7;
// Relative slack so that an extent that is a whole number of cells (10 m / 0.05 m) is not
// rounded up to one more cell by floating-point noise.
constexpr double kCellCountSlack = 1e-6;
constexpr int kMaxSupportStates = 100000;

// The run budget (docs/scenarios.md, "Size limits"): what one replay may need, about 2 GB of
// memory. Each limit is on the product that decides memory or time, estimated from the file
// alone; a value past a kMax* is an error, past a kWarn* a warning (slow but runs).
constexpr double kControlPeriodS = 0.01;         // SimulatorSettings::control_period_s
constexpr double kMaxSimulatorSteps = 1e6;       // executed states: mission time / 10 ms
constexpr double kReferencePointsPerInterval = 21;  // IncrementalPlannerSettings, + the support
constexpr double kMaxStoredPlanSamples = 1e7;    // every step keeps its remaining plan
constexpr double kMaxResidualBlocks = 1e6;       // Ceres residual blocks of one window
constexpr double kWarnResidualBlocks = 1e5;
constexpr double kMaxSphereChecks = 5e6;         // (states × checks) × spheres per window
constexpr double kWarnSphereChecks = 1e6;
constexpr int kMaxInterpolationPoints = 1000;
constexpr std::size_t kMaxSpheres = 10000;
constexpr std::size_t kWarnSpheres = 100;
constexpr int kMaxSamplesPerBatch = 100000;
constexpr int kWarnSamplesPerBatch = 10000;
constexpr double kWarnBudgetS = 60.0;            // BIT* per (re)plan, with no iteration cap
constexpr double kMaxEdgeSamples = 1e6;          // world diagonal / edge_resolution
constexpr double kWarnEdgeSamples = 1e4;
constexpr double kMaxGpSamples = 5000;           // GP Cholesky factor: n² doubles, twice
constexpr double kWarnGpSamples = 1000;
constexpr int kMaxBitStarSteps = 2000;           // the episode's step cap for BIT*
constexpr double kBitStarStepM = 0.25;           // BitStarPlannerSettings::step_distance_m
constexpr double kMaxFieldCellSteps = 1e8;       // belief field cells written × steps
constexpr double kWarnFieldCellSteps = 1e7;
constexpr int kMaxSnapshots = 1000;
constexpr int kWarnIterations = 1000;
constexpr double kWarnBeta = 1e-6;

std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

std::string formatError(const SourceLocation& where, const std::string& key_path,
                        const std::string& message) {
  std::ostringstream os;
  os << where.file;
  if (where.line > 0) os << ':' << where.line << ':' << where.column;
  if (!where.file.empty() || where.line > 0) os << ": ";
  if (!key_path.empty()) os << key_path << ": ";
  os << message;
  return oneLine(os.str());
}

// A count: exact up to 10⁹, then three significant digits.
std::string formatCount(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), value < 1e9 ? "%.0f" : "%.3g", value);
  return buffer;
}

std::string formatBounds(const WorldBounds& b) {
  return "[" + formatNumber(b.min.x()) + ", " + formatNumber(b.max.x()) + "] x [" +
         formatNumber(b.min.y()) + ", " + formatNumber(b.max.y()) + "]";
}

// Cells needed to cover `extent` at `resolution`, as a double so huge counts cannot overflow.
double cellsToCover(double extent, double resolution) {
  return std::max(1.0, std::ceil(extent / resolution - kCellCountSlack));
}

class Parser;

// A YAML map whose keys were checked against the allowed list; lookups by key name.
class Section {
 public:
  Section(Parser* parser, const YAML::Node& node, std::string path,
          std::vector<std::string> allowed);

  bool has(const std::string& key) const { return values_.count(key) > 0; }
  std::string path(const std::string& key) const { return childPath(path_, key); }
  YAML::Node get(const std::string& key) const {
    const auto it = values_.find(key);
    return it == values_.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  }
  // The value of a key that must be present; a missing key is reported at this section.
  YAML::Node require(const std::string& key, const std::string& why = "") const;

  // Parses key into *out when present; returns whether it was.
  template <typename T>
  bool read(const std::string& key, T* out) const;
  // Parses a key that must be present.
  template <typename T>
  void readRequired(const std::string& key, T* out) const;

 private:
  Parser* parser_;
  std::string path_;
  std::map<std::string, YAML::Node> values_;
};

class Parser {
 public:
  explicit Parser(Scenario* scenario) : scenario_(*scenario) {}

  [[noreturn]] void fail(const std::string& at_path, const std::string& key_path,
                         const std::string& message) const {
    throw ScenarioError(scenario_.locate(at_path), key_path, message);
  }
  [[noreturn]] void fail(const std::string& key_path, const std::string& message) const {
    fail(key_path, key_path, message);
  }
  [[noreturn]] void failAt(const YAML::Node& node, const std::string& key_path,
                           const std::string& message) const {
    throw ScenarioError(locationOf(scenario_.file, node.Mark()), key_path, message);
  }

  int lineOf(const std::string& path) const { return scenario_.locate(path).line; }

  void record(const std::string& path, const YAML::Node& node) {
    scenario_.locations[path] = locationOf(scenario_.file, node.Mark());
  }

  Section section(const YAML::Node& node, const std::string& path,
                  std::vector<std::string> allowed) {
    return Section(this, node, path, std::move(allowed));
  }

  // The items of a list, each recorded at path[i].
  std::vector<YAML::Node> list(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence()) fail(path, "expected a list, got " + describe(node));
    std::vector<YAML::Node> items;
    for (std::size_t i = 0; i < node.size(); ++i) {
      record(elementPath(path, i), node[i]);
      items.push_back(node[i]);
    }
    return items;
  }

  // A scalar of the key's type (yaml_document.h: scalarValue), or the key's error.
  template <typename T>
  void parse(const YAML::Node& node, const std::string& path, T* out) const {
    const std::string error = scalarValue(node, out);
    if (!error.empty()) fail(path, error);
  }

  void parse(const YAML::Node& node, const std::string& path, Eigen::Vector2d* out) {
    if (!node.IsSequence() || node.size() != 2) {
      fail(path, "expected [x, y] (a list of 2 numbers), got " + describe(node));
    }
    const std::vector<YAML::Node> items = list(node, path);
    for (int i = 0; i < 2; ++i) parse(items[i], elementPath(path, i), &(*out)[i]);
  }

  // A string from a closed set of names.
  template <typename E>
  E choice(const YAML::Node& node, const std::string& path,
           const std::vector<std::pair<std::string, E>>& options) const {
    std::string text;
    parse(node, path, &text);
    std::vector<std::string> names;
    for (const auto& [name, value] : options) {
      if (text == name) return value;
      names.push_back(name);
    }
    fail(path, "must be one of " + joinNames(names) + ", got '" + text + "'");
  }

  // A string turned into a value by a library parse function that throws
  // std::invalid_argument with its own explanation.
  template <typename ParseFunction>
  auto parseName(const YAML::Node& node, const std::string& path, ParseFunction parse_name) const {
    std::string text;
    parse(node, path, &text);
    try {
      return parse_name(text);
    } catch (const std::invalid_argument& e) {
      fail(path, e.what());
    }
  }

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

Section::Section(Parser* parser, const YAML::Node& node, std::string path,
                 std::vector<std::string> allowed)
    : parser_(parser), path_(std::move(path)) {
  if (!node.IsMap()) {
    parser_->fail(path_,
                  "expected a map with keys " + joinNames(allowed) + ", got " + describe(node));
  }
  for (const auto& entry : node) {
    // Copies: the iterator yields a temporary pair, so references into it would dangle.
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) {
      parser_->failAt(key, path_, "keys must be plain names, got " + describe(key));
    }
    const std::string name = key.Scalar();
    const std::string key_path = childPath(path_, name);
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string message = "unknown key";
      const std::string closest = closestName(name, allowed);
      if (!closest.empty()) message += " (did you mean '" + closest + "'?)";
      parser_->failAt(key, key_path, message + "; allowed keys: " + joinNames(allowed));
    }
    if (has(name)) {
      parser_->failAt(key, key_path,
                      "duplicate key (first written at line " +
                          std::to_string(parser_->lineOf(key_path)) + ")");
    }
    parser_->record(key_path, key);
    values_[name] = entry.second;
  }
}

YAML::Node Section::require(const std::string& key, const std::string& why) const {
  if (!has(key)) {
    parser_->fail(path_, path(key), "missing required key" + (why.empty() ? "" : " (" + why + ")"));
  }
  return get(key);
}

template <typename T>
bool Section::read(const std::string& key, T* out) const {
  if (!has(key)) return false;
  parser_->parse(get(key), path(key), out);
  return true;
}

template <typename T>
void Section::readRequired(const std::string& key, T* out) const {
  parser_->parse(require(key), path(key), out);
}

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
  const Section hazard = section(root.get("hazard"), "hazard", {"sources"});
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
  if (!root.has("risk")) return;
  ScenarioRisk& risk = scenario_.risk;
  const Section section_risk =
      section(root.get("risk"), "risk",
              {"enabled", "metric", "beta", "alpha", "alpha_plan", "gamma", "gradient", "sigma",
               "check"});
  section_risk.read("enabled", &risk.enabled);
  if (section_risk.has("metric")) {
    risk.cost.metric =
        parseName(section_risk.get("metric"), section_risk.path("metric"), parseRiskMetricKind);
  }
  section_risk.read("beta", &risk.cost.beta);
  section_risk.read("alpha", &risk.cost.alpha);
  section_risk.read("gamma", &risk.cost.gamma);
  if (section_risk.has("gradient")) {
    risk.cost.gradient_form = choice<RiskGradientForm>(
        section_risk.get("gradient"), section_risk.path("gradient"),
        {{"exact", RiskGradientForm::kExact}, {"conservative", RiskGradientForm::kConservative}});
  }
  section_risk.read("sigma", &risk.sigma);
  double alpha_plan = 0.0;
  if (section_risk.read("alpha_plan", &alpha_plan)) risk.alpha_plan = alpha_plan;
  if (section_risk.has("check")) {
    risk.check_whole_plan = choice<bool>(section_risk.get("check"), section_risk.path("check"),
                                         {{"whole_plan", true}, {"execution", false}});
  }
}

void Parser::parsePlanner(const Section& root) {
  ScenarioPlanner& planner = scenario_.planner;
  planner.bitstar.trigger_beta = scenario_.risk.cost.beta / 5.0;
  if (!root.has("planner")) return;
  const Section section_planner =
      section(root.get("planner"), "planner", {"type", "igpmp2", "bitstar"});
  if (section_planner.has("type")) {
    planner.type =
        choice<PlannerKind>(section_planner.get("type"), section_planner.path("type"),
                            {{"igpmp2", PlannerKind::kIgpmp2}, {"bitstar", PlannerKind::kBitStar}});
  }
  if (section_planner.has("igpmp2")) {
    Igpmp2Settings& s = planner.igpmp2;
    const Section igpmp2 = section(
        section_planner.get("igpmp2"), section_planner.path("igpmp2"),
        {"support_states", "qc", "obstacle_sigma", "obstacle_epsilon", "interpolation_points",
         "nonholonomic_sigma", "velocity_sigma", "max_iterations", "linear_solver"});
    igpmp2.read("support_states", &s.support_states);
    igpmp2.read("qc", &s.qc);
    igpmp2.read("obstacle_sigma", &s.obstacle_sigma);
    igpmp2.read("obstacle_epsilon", &s.obstacle_epsilon);
    igpmp2.read("interpolation_points", &s.interpolation_points);
    igpmp2.read("nonholonomic_sigma", &s.nonholonomic_sigma);
    igpmp2.read("velocity_sigma", &s.velocity_sigma);
    igpmp2.read("max_iterations", &s.max_iterations);
    if (igpmp2.has("linear_solver")) {
      s.linear_solver = choice<ceres::LinearSolverType>(
          igpmp2.get("linear_solver"), igpmp2.path("linear_solver"),
          {{"dense_qr", ceres::DENSE_QR},
           {"sparse_normal_cholesky", ceres::SPARSE_NORMAL_CHOLESKY}});
    }
  }
  if (section_planner.has("bitstar")) {
    BitStarSettings& s = planner.bitstar;
    const Section bitstar = section(
        section_planner.get("bitstar"), section_planner.path("bitstar"),
        {"budget_s", "max_iterations", "edge_resolution", "trigger_beta", "samples_per_batch"});
    bitstar.read("budget_s", &s.budget_s);
    bitstar.read("max_iterations", &s.max_iterations);
    bitstar.read("edge_resolution", &s.edge_resolution);
    bitstar.read("trigger_beta", &s.trigger_beta);
    bitstar.read("samples_per_batch", &s.samples_per_batch);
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

// Value checks on the struct, each failure located through Scenario::locate.
class Checker {
 public:
  explicit Checker(const Scenario& scenario) : scenario_(scenario) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw ScenarioError(scenario_.locate(path), path, message);
  }
  void require(bool ok, const std::string& path, const std::string& message) const {
    if (!ok) fail(path, message);
  }
  void finite(double value, const std::string& path) const {
    require(std::isfinite(value), path, "must be a finite number, got " + formatNumber(value));
  }
  void finite(const Eigen::Vector2d& value, const std::string& path) const {
    for (int i = 0; i < 2; ++i) finite(value[i], elementPath(path, i));
  }
  void positive(double value, const std::string& path) const {
    finite(value, path);
    require(value > 0.0, path, "must be > 0, got " + formatNumber(value));
  }
  void nonNegative(double value, const std::string& path) const {
    finite(value, path);
    require(value >= 0.0, path, "must be >= 0, got " + formatNumber(value));
  }
  void inRange(double value, double lo, double hi, bool open, const std::string& path,
               const std::string& range_text) const {
    const bool inside = open ? (value > lo && value < hi) : (value >= lo && value <= hi);
    require(inside, path, "must be in " + range_text + ", got " + formatNumber(value));
  }
  void atLeast(int value, int lo, const std::string& path) const {
    require(value >= lo, path,
            "must be >= " + std::to_string(lo) + ", got " + std::to_string(value));
  }
  void gridSize(const WorldBounds& bounds, double resolution, const std::string& path) const {
    const Eigen::Vector2d extent = bounds.max - bounds.min;
    const double nx = cellsToCover(extent.x(), resolution);
    const double ny = cellsToCover(extent.y(), resolution);
    require(nx <= kMaxCellsPerSide && ny <= kMaxCellsPerSide && nx * ny <= kMaxCells, path,
            formatNumber(resolution) + " m gives a " + formatNumber(nx) + " x " + formatNumber(ny) +
                " grid; at most " + formatNumber(kMaxCellsPerSide) + " cells per side and " +
                formatNumber(kMaxCells) + " in total are allowed");
  }

  void checkAll() const;

 private:
  void checkWorldAndMap() const;
  void checkRobotAndPoses() const;
  void checkHazardSensorGp() const;
  void checkRisk() const;
  void checkPlanner() const;
  void checkOutputsAndExpect() const;
  void checkBudget() const;

  const Scenario& scenario_;
};

// What a run of the scenario will need, estimated from the file (see the kMax* constants).
struct RunEstimate {
  double mission_time_s = 0.0;   // iGPMP2: duration; BIT*: straight line / speed
  double simulator_steps = 0.0;  // executed states
  double steps = 0.0;            // planning steps (one belief field each)
  double stored_plan_samples = 0.0;
  double residual_blocks = 0.0;
  double sphere_checks = 0.0;
  double edge_samples = 0.0;
  double gp_samples = 0.0;
  double field_cells = 0.0;
};

RunEstimate estimateRun(const Scenario& s) {
  RunEstimate e;
  const double straight = (s.goal.position - s.start.position).norm();
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  const double spacing = s.sensor.spacing;
  if (bitstar) {
    // As makeBitStar: the speed limit, or the straight line over the duration (at least 0.1).
    const double speed =
        s.robot.max_speed_mps.value_or(std::max(0.1, straight / s.duration_s));
    const double step_m = spacing > 0.0 ? spacing : kBitStarStepM;
    e.mission_time_s = straight / speed;
    e.steps = std::min<double>(kMaxBitStarSteps, std::ceil(straight / step_m) + 1);
    e.stored_plan_samples = 0.0;  // BIT*'s plans are short polylines
  } else {
    const double n = s.planner.igpmp2.support_states;
    e.mission_time_s = s.duration_s;
    e.steps = n + 1;
    e.stored_plan_samples = n * (n + 1) / 2 * kReferencePointsPerInterval;
    const double m = s.planner.igpmp2.interpolation_points;
    e.residual_blocks = n * (2 * m + 3);
    e.sphere_checks = n * (m + 1) * static_cast<double>(s.robot.spheres.size());
  }
  e.simulator_steps = e.mission_time_s / kControlPeriodS;
  // One reading per step, or one per `spacing` of path (at most one per executed state).
  e.gp_samples = spacing > 0.0 ? std::min(e.simulator_steps, straight / spacing) + 1 : e.steps;
  if (bitstar && spacing > 0.0) e.gp_samples = std::max(e.gp_samples, e.steps);
  const Eigen::Vector2d extent = s.world.bounds.max - s.world.bounds.min;
  e.edge_samples = bitstar ? extent.norm() / s.planner.bitstar.edge_resolution : 0.0;
  const double dx = s.outputs.field_resolution;
  e.field_cells = (std::floor(extent.x() / dx) + 1) * (std::floor(extent.y() / dx) + 1);
  return e;
}

void Checker::checkAll() const {
  checkWorldAndMap();
  checkRobotAndPoses();
  checkHazardSensorGp();
  checkRisk();
  checkPlanner();
  checkOutputsAndExpect();
  checkBudget();
}

void Checker::checkBudget() const {
  const Scenario& s = scenario_;
  // run.json and metrics carry the name; JSON needs UTF-8, and the default (the file's stem)
  // or a scenario built in code did not pass the file's UTF-8 check.
  require(firstInvalidUtf8(s.name) == std::string::npos, "name",
          "must be UTF-8 text" + std::string(s.locations.count("name")
                                                 ? ""
                                                 : " (it defaults to the file name; set name)"));
  const RunEstimate e = estimateRun(s);
  auto over = [&](double value, double limit, const std::string& path, const std::string& what) {
    require(value <= limit, path,
            what + " = " + formatCount(value) + " exceeds the run budget of " +
                formatCount(limit) + " (docs/scenarios.md, size limits)");
  };
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  if (bitstar && s.robot.max_speed_mps) {
    over(e.simulator_steps, kMaxSimulatorSteps, "robot.max_speed",
         "mission time (straight line / max_speed) / 10 ms control period");
  } else {
    over(e.simulator_steps, kMaxSimulatorSteps, "duration",
         bitstar ? "mission time / 10 ms control period" : "duration / 10 ms control period");
  }
  if (!bitstar) {
    const std::string g = "planner.igpmp2.";
    over(e.stored_plan_samples, kMaxStoredPlanSamples, g + "support_states",
         "stored plan samples (N(N + 1)/2 · 21)");
    require(s.planner.igpmp2.interpolation_points <= kMaxInterpolationPoints,
            g + "interpolation_points",
            "must be <= " + std::to_string(kMaxInterpolationPoints) + ", got " +
                std::to_string(s.planner.igpmp2.interpolation_points));
    over(e.residual_blocks, kMaxResidualBlocks, g + "interpolation_points",
         "residual blocks per window (N · (2 · interpolation_points + 3))");
    over(e.sphere_checks, kMaxSphereChecks, "robot.spheres",
         "sphere checks per window (N · (interpolation_points + 1) · spheres)");
  }
  require(s.robot.spheres.size() <= kMaxSpheres, "robot.spheres",
          "at most " + std::to_string(kMaxSpheres) + " spheres, got " +
              std::to_string(s.robot.spheres.size()));
  const std::string b = "planner.bitstar.";
  require(s.planner.bitstar.samples_per_batch <= kMaxSamplesPerBatch, b + "samples_per_batch",
          "must be <= " + std::to_string(kMaxSamplesPerBatch) + ", got " +
              std::to_string(s.planner.bitstar.samples_per_batch));
  if (bitstar) {
    over(e.edge_samples, kMaxEdgeSamples, b + "edge_resolution",
         "risk samples along a world-diagonal edge");
  }
  over(e.gp_samples, kMaxGpSamples, s.sensor.spacing > 0.0 ? "sensor.spacing" : "duration",
       "GP samples (mission length / sensor.spacing, at most one per 10 ms)");
  over(e.field_cells * e.steps, kMaxFieldCellSteps, "outputs.field_resolution",
       "belief field cells written (cells · steps)");
  require(s.outputs.snapshot_count <= kMaxSnapshots, "outputs.snapshots",
          "at most " + std::to_string(kMaxSnapshots) + " snapshots, got " +
              std::to_string(s.outputs.snapshot_count));
  require(s.outputs.snapshot_steps.size() <= static_cast<std::size_t>(kMaxSnapshots),
          "outputs.snapshots",
          "at most " + std::to_string(kMaxSnapshots) + " snapshots, got " +
              std::to_string(s.outputs.snapshot_steps.size()));
}

void Checker::checkWorldAndMap() const {
  const ScenarioWorld& world = scenario_.world;
  finite(world.bounds.min, "world.min");
  finite(world.bounds.max, "world.max");
  require((world.bounds.max.array() > world.bounds.min.array()).all(), "world.max",
          "must exceed world.min " + formatPoint(world.bounds.min) + " in x and y, got " +
              formatPoint(world.bounds.max));
  positive(world.resolution, "world.resolution");
  if (scenario_.map.grid.width() == 0) gridSize(world.bounds, world.resolution, "world.resolution");

  const ObstacleSet& obstacles = scenario_.map.obstacles;
  for (std::size_t i = 0; i < obstacles.circles.size(); ++i) {
    const std::string path = elementPath("map.circles", i);
    finite(obstacles.circles[i].centre, path + ".centre");
    positive(obstacles.circles[i].radius, path + ".radius");
  }
  for (std::size_t i = 0; i < obstacles.rectangles.size(); ++i) {
    const std::string path = elementPath("map.rectangles", i);
    const RectangleObstacle& rectangle = obstacles.rectangles[i];
    finite(rectangle.centre, path + ".centre");
    for (int k = 0; k < 2; ++k) positive(rectangle.size[k], elementPath(path + ".size", k));
    finite(rectangle.yaw_rad, path + ".yaw");
  }
  for (std::size_t i = 0; i < obstacles.polygons.size(); ++i) {
    const std::string path = elementPath("map.polygons", i) + ".vertices";
    const std::vector<Eigen::Vector2d>& vertices = obstacles.polygons[i].vertices;
    require(vertices.size() >= 3, path,
            "a polygon needs at least 3 vertices, got " + std::to_string(vertices.size()));
    double twice_area = 0.0;  // shoelace formula
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      finite(vertices[k], elementPath(path, k));
      const Eigen::Vector2d& a = vertices[k];
      const Eigen::Vector2d& b = vertices[(k + 1) % vertices.size()];
      twice_area += a.x() * b.y() - b.x() * a.y();
    }
    require(twice_area != 0.0, path, "the polygon has zero area");
  }
}

void Checker::checkRobotAndPoses() const {
  const ScenarioRobot& robot = scenario_.robot;
  require(!robot.spheres.empty(), "robot.spheres", "the robot needs at least one sphere");
  for (std::size_t i = 0; i < robot.spheres.size(); ++i) {
    const std::string path = elementPath("robot.spheres", i);
    positive(robot.spheres[i].radius, path + ".radius");
    finite(robot.spheres[i].offset, path + ".offset");
  }
  if (robot.max_speed_mps) positive(*robot.max_speed_mps, "robot.max_speed");
  if (robot.nominal_speed_mps) positive(*robot.nominal_speed_mps, "robot.nominal_speed");
  positive(robot.max_turn_rate_radps, "robot.max_turn_rate");
  positive(robot.max_deceleration_mps2, "robot.max_deceleration");
  positive(scenario_.goal_heading_tolerance, "goal.heading_tolerance");
  if (scenario_.mission_time_limit_s) {
    positive(*scenario_.mission_time_limit_s, "mission_time_limit");
    require(*scenario_.mission_time_limit_s >= scenario_.duration_s, "mission_time_limit",
            "must be at least duration = " + formatNumber(scenario_.duration_s) + ", got " +
                formatNumber(*scenario_.mission_time_limit_s));
  }
  for (const auto& [key, pose] :
       {std::pair<std::string, const ScenarioPose*>{"start", &scenario_.start},
        {"goal", &scenario_.goal}}) {
    finite(pose->position, key + ".position");
    finite(pose->heading_rad, key + ".heading");
  }
  positive(scenario_.goal_tolerance, "goal_tolerance");
  positive(scenario_.duration_s, "duration");
}

void Checker::checkHazardSensorGp() const {
  for (std::size_t i = 0; i < scenario_.hazard_sources.size(); ++i) {
    const std::string path = elementPath("hazard.sources", i);
    const HazardSource& source = scenario_.hazard_sources[i];
    positive(source.gain, path + ".gain");
    finite(source.centre, path + ".centre");
    positive(source.width_x, path + ".width[0]");
    positive(source.width_y, path + ".width[1]");
    finite(source.phase, path + ".phase");
    inRange(source.phase, 0.0, 1.0, false, path + ".phase", "[0, 1]");
    nonNegative(source.orbit_radius, path + ".orbit_radius");
  }
  nonNegative(scenario_.sensor.noise_variance, "sensor.noise_variance");
  nonNegative(scenario_.sensor.spacing, "sensor.spacing");

  const GpHyperparameters& hyper = scenario_.gp.hyperparameters;
  positive(hyper.signal_variance, "gp.signal_variance");
  positive(hyper.length_scale, "gp.length_scale");
  if (!(hyper.noise_variance > 0.0) && scenario_.locations.count("gp.noise_variance") == 0) {
    fail("gp.noise_variance", "must be > 0, but defaults to sensor.noise_variance = " +
                                  formatNumber(scenario_.sensor.noise_variance) +
                                  "; set gp.noise_variance");
  }
  positive(hyper.noise_variance, "gp.noise_variance");
  atLeast(scenario_.gp.fit_period, 0, "gp.fit_period");
}

void Checker::checkRisk() const {
  const ScenarioRisk& risk = scenario_.risk;
  finite(risk.cost.beta, "risk.beta");
  inRange(risk.cost.beta, 0.0, 1.0, true, "risk.beta", "(0, 1)");
  positive(risk.cost.alpha, "risk.alpha");
  if (risk.alpha_plan) {
    positive(*risk.alpha_plan, "risk.alpha_plan");
    require(*risk.alpha_plan <= risk.cost.alpha, "risk.alpha_plan",
            "must not exceed risk.alpha = " + formatNumber(risk.cost.alpha) + ", got " +
                formatNumber(*risk.alpha_plan));
  }
  positive(risk.cost.gamma, "risk.gamma");
  positive(risk.sigma, "risk.sigma");
}

void Checker::checkPlanner() const {
  const Igpmp2Settings& igpmp2 = scenario_.planner.igpmp2;
  const std::string g = "planner.igpmp2.";
  atLeast(igpmp2.support_states, 1, g + "support_states");
  require(igpmp2.support_states <= kMaxSupportStates, g + "support_states",
          "must be <= " + std::to_string(kMaxSupportStates) + ", got " +
              std::to_string(igpmp2.support_states));
  positive(igpmp2.qc, g + "qc");
  positive(igpmp2.obstacle_sigma, g + "obstacle_sigma");
  nonNegative(igpmp2.obstacle_epsilon, g + "obstacle_epsilon");
  atLeast(igpmp2.interpolation_points, 0, g + "interpolation_points");
  positive(igpmp2.nonholonomic_sigma, g + "nonholonomic_sigma");
  positive(igpmp2.velocity_sigma, g + "velocity_sigma");
  atLeast(igpmp2.max_iterations, 1, g + "max_iterations");
  require(igpmp2.linear_solver == ceres::DENSE_QR ||
              igpmp2.linear_solver == ceres::SPARSE_NORMAL_CHOLESKY,
          g + "linear_solver", "must be dense_qr or sparse_normal_cholesky");

  require(scenario_.planner.type != PlannerKind::kBitStar ||
              scenario_.robot.type == RobotType::kPoint,
          "planner.type",
          "BIT* plans for the point robot only (the robot is " +
              toString(scenario_.robot.type) + "); use igpmp2");
  const BitStarSettings& bitstar = scenario_.planner.bitstar;
  const std::string b = "planner.bitstar.";
  positive(bitstar.budget_s, b + "budget_s");
  atLeast(bitstar.max_iterations, 0, b + "max_iterations");
  positive(bitstar.edge_resolution, b + "edge_resolution");
  finite(bitstar.trigger_beta, b + "trigger_beta");
  // β′ < β: the trigger compares the new estimate against the old, more conservative bound.
  inRange(bitstar.trigger_beta, 0.0, scenario_.risk.cost.beta, true, b + "trigger_beta",
          "(0, risk.beta = " + formatNumber(scenario_.risk.cost.beta) + ")");
  atLeast(bitstar.samples_per_batch, 1, b + "samples_per_batch");
}

void Checker::checkOutputsAndExpect() const {
  const ScenarioOutputs& outputs = scenario_.outputs;
  for (std::size_t i = 0; i < outputs.snapshot_steps.size(); ++i) {
    const std::string path = elementPath("outputs.snapshots", i);
    atLeast(outputs.snapshot_steps[i], 0, path);
    require(i == 0 || outputs.snapshot_steps[i] > outputs.snapshot_steps[i - 1], path,
            "snapshot steps must be increasing, got " + std::to_string(outputs.snapshot_steps[i]) +
                " after " + std::to_string(i > 0 ? outputs.snapshot_steps[i - 1] : 0));
  }
  atLeast(outputs.snapshot_count, 0, "outputs.snapshots");
  positive(outputs.field_resolution, "outputs.field_resolution");
  gridSize(scenario_.world.bounds, outputs.field_resolution, "outputs.field_resolution");
  nonNegative(scenario_.expect.max_hazard, "expect.max_hazard");
}

void checkPose(const Scenario& scenario, const World& world, const RobotModel& robot,
               const CollisionChecker& checker, const std::string& key, const ScenarioPose& pose) {
  auto fail = [&](const std::string& message) {
    throw ScenarioError(scenario.locate(key), key, message);
  };
  if (!world.bounds.contains(pose.position)) {
    fail("position " + formatPoint(pose.position) + " is outside the world bounds " +
         formatBounds(world.bounds));
  }
  const CollisionReport report = checker.check(robot, {toConfiguration(pose, robot.type())});
  if (!report.inside_bounds) {
    fail("the robot at " + formatPoint(pose.position) + " reaches outside the world bounds " +
         formatBounds(world.bounds) + " (body sphere centred at " +
         formatPoint(report.first_collision_point) + ")");
  }
  if (!report.collision_free) {
    fail("the robot at " + formatPoint(pose.position) +
         " overlaps an obstacle (body sphere centred at " +
         formatPoint(report.first_collision_point) + ", clearance " +
         formatMeasure(report.min_clearance) + " m)");
  }
}

}  // namespace

ScenarioError::ScenarioError(SourceLocation location, std::string key_path, std::string message)
    : std::runtime_error(formatError(location, key_path, message)),
      location_(std::move(location)),
      key_path_(std::move(key_path)),
      message_(oneLine(std::move(message))) {}

SourceLocation Scenario::locate(const std::string& key_path) const {
  std::string path = key_path;
  while (true) {
    const auto it = locations.find(path);
    if (it != locations.end()) return it->second;
    if (path.empty()) return {file, 0, 0};
    const std::size_t cut = path.find_last_of(".[");
    path = cut == std::string::npos ? "" : path.substr(0, cut);
  }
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

void checkScenarioValues(const Scenario& scenario) { Checker(scenario).checkAll(); }

double priorRisk(const Scenario& s) {
  return RiskMetric(s.risk.cost.metric, s.risk.cost.beta)
      .value(0.0, std::sqrt(s.gp.hyperparameters.signal_variance));
}

std::vector<std::string> scenarioWarnings(const Scenario& s) {
  std::vector<std::string> warnings;
  const RunEstimate e = estimateRun(s);
  auto warn = [&](bool slow, const std::string& path, const std::string& message) {
    if (slow) warnings.push_back(formatError(s.locate(path), path, "warning: " + message));
  };
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  if (!bitstar) {
    const std::string g = "planner.igpmp2.";
    warn(e.residual_blocks > kWarnResidualBlocks, g + "interpolation_points",
         formatCount(e.residual_blocks) + " residual blocks per window; every replan will be slow");
    warn(e.sphere_checks > kWarnSphereChecks, "robot.spheres",
         formatCount(e.sphere_checks) + " sphere checks per window; every replan will be slow");
    warn(s.planner.igpmp2.max_iterations > kWarnIterations, g + "max_iterations",
         std::to_string(s.planner.igpmp2.max_iterations) +
             " Ceres iterations per replan may take long");
  }
  warn(s.robot.spheres.size() > kWarnSpheres, "robot.spheres",
       std::to_string(s.robot.spheres.size()) +
           " spheres; every collision check and obstacle factor scales with the count");
  if (bitstar) {
    const std::string b = "planner.bitstar.";
    warn(s.planner.bitstar.max_iterations == 0 && s.planner.bitstar.budget_s > kWarnBudgetS,
         b + "budget_s",
         "each (re)plan runs for " + formatNumber(s.planner.bitstar.budget_s) +
             " s with no iteration cap (planner.bitstar.max_iterations: 0), and BIT*'s memory "
             "grows with its batches");
    warn(s.planner.bitstar.samples_per_batch > kWarnSamplesPerBatch, b + "samples_per_batch",
         std::to_string(s.planner.bitstar.samples_per_batch) + " samples per batch will be slow");
    warn(e.edge_samples > kWarnEdgeSamples, b + "edge_resolution",
         formatCount(e.edge_samples) + " risk samples per long edge will be slow");
  }
  warn(e.gp_samples > kWarnGpSamples, s.sensor.spacing > 0.0 ? "sensor.spacing" : "duration",
       "about " + formatCount(e.gp_samples) +
           " GP samples; each GP update and risk query grows with the square of the count");
  warn(e.field_cells * e.steps > kWarnFieldCellSteps, "outputs.field_resolution",
       formatCount(e.field_cells * e.steps) + " belief field cells written (cells · steps)");
  if (s.risk.enabled) {
    // What the belief says about every place not yet sensed.
    const double prior = priorRisk(s);
    const double alpha = s.risk.cost.alpha;
    const double noise = std::sqrt(s.sensor.noise_variance);
    warn(prior > alpha, "gp.signal_variance",
         "the prior risk of unexplored space (r_beta of N(0, signal_variance) = " +
             formatMeasure(prior) + ") is above alpha = " + formatNumber(alpha) +
             ": every place the robot has not sensed counts as unsafe, so it may not move");
    warn(prior <= alpha && prior >= alpha - noise, "gp.signal_variance",
         "the prior risk of unexplored space (r_beta of N(0, signal_variance) = " +
             formatMeasure(prior) + ") is within one sensor noise sigma (" + formatMeasure(noise) +
             ") under alpha = " + formatNumber(alpha) +
             ": the robot trusts unexplored space and learns of a hazard only on its slope");
  }
  warn(s.risk.cost.beta < kWarnBeta, "risk.beta",
       formatNumber(s.risk.cost.beta) + " is far in the tail; the risk is ill-conditioned and "
       "planning may be slow (0.05 is the 95 % level)");
  return warnings;
}

std::vector<std::string> scenarioExplanation(const Scenario& s) {
  std::vector<std::string> lines;
  const Eigen::Vector2d extent = s.world.bounds.max - s.world.bounds.min;
  const double cells_x = cellsToCover(extent.x(), s.world.resolution);
  const double cells_y = cellsToCover(extent.y(), s.world.resolution);
  lines.push_back("world: " + formatPoint(s.world.bounds.min) + " to " +
                  formatPoint(s.world.bounds.max) + " m; " +
                  (s.map.map_server.empty()
                       ? std::to_string(s.map.obstacles.circles.size() +
                                        s.map.obstacles.rectangles.size() +
                                        s.map.obstacles.polygons.size()) +
                             " obstacle primitive(s) rasterised on a " + formatCount(cells_x) +
                             " x " + formatCount(cells_y) + " grid at " +
                             formatNumber(s.world.resolution) + " m"
                       : "map_server map " + s.map.map_server + " (" +
                             std::to_string(s.map.grid.width()) + " x " +
                             std::to_string(s.map.grid.height()) + " cells)"));
  lines.push_back("robot: " + toString(s.robot.type) + ", start " + formatPoint(s.start.position) +
                  ", goal " + formatPoint(s.goal.position) + ", straight line " +
                  formatMeasure((s.goal.position - s.start.position).norm()) + " m");
  lines.push_back("hazard: " + std::to_string(s.hazard_sources.size()) + " source(s)");
  for (std::size_t i = 0; i < s.hazard_sources.size(); ++i) {
    const HazardSource& h = s.hazard_sources[i];
    lines.push_back("  hazard.sources[" + std::to_string(i) + "]: peak " + formatNumber(h.gain) +
                    " at " + formatPoint(h.peak()) + " (centre " + formatPoint(h.centre) +
                    " moved " + formatNumber(h.orbit_radius) + " m by orbit_radius at phase " +
                    formatNumber(h.phase) + "), widths " + formatNumber(h.width_x) + " x " +
                    formatNumber(h.width_y) + " m");
  }
  const double prior = priorRisk(s);
  const double alpha = s.risk.cost.alpha;
  lines.push_back(
      "risk: alpha " + formatNumber(alpha) + "; prior risk of unexplored space (r_beta of N(0, " +
      formatNumber(s.gp.hyperparameters.signal_variance) + ")) " + formatMeasure(prior) +
      (prior > alpha ? ", above alpha: unexplored space counts as unsafe"
                     : ", " + formatMeasure(alpha - prior) + " under alpha: unexplored space "
                                                             "counts as safe until sensed"));
  const RunEstimate e = estimateRun(s);
  lines.push_back("run: " + formatCount(e.steps) + " planning steps over " +
                  formatMeasure(e.mission_time_s) + " s and about " + formatCount(e.gp_samples) +
                  " GP samples along the straight line (sensor.spacing " +
                  formatNumber(s.sensor.spacing) + " m); a detour adds steps and samples");
  return lines;
}

World buildWorld(const Scenario& scenario) {
  const ScenarioWorld& w = scenario.world;
  OccupancyGrid grid = scenario.map.grid;
  if (grid.width() == 0) {
    const Eigen::Vector2d extent = w.bounds.max - w.bounds.min;
    grid = rasterize(scenario.map.obstacles, w.bounds.min, w.resolution,
                     static_cast<int>(cellsToCover(extent.x(), w.resolution)),
                     static_cast<int>(cellsToCover(extent.y(), w.resolution)));
  }
  return makeWorld(std::move(grid), w.bounds);
}

RobotModel buildRobot(const Scenario& scenario) {
  return RobotModel(scenario.robot.type, scenario.robot.spheres);
}

Eigen::VectorXd toConfiguration(const ScenarioPose& pose, RobotType type) {
  if (type == RobotType::kPoint) return pose.position;
  return Eigen::Vector3d(pose.position.x(), pose.position.y(), pose.heading_rad);
}

void validateScenario(const Scenario& scenario, const World& world) {
  const RobotModel robot = buildRobot(scenario);
  const CollisionChecker checker(world);
  checkPose(scenario, world, robot, checker, "start", scenario.start);
  checkPose(scenario, world, robot, checker, "goal", scenario.goal);
}

}  // namespace riskplan
