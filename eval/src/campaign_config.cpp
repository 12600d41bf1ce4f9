// Campaign file loader (docs/campaigns.md).
//
// Decisions:
// - Strict in the scenario loader's way (core/src/scenario.cpp): unknown and duplicate keys,
//   wrong types, quoted numbers and non-finite values are errors reported as
//   `file:line:col: key.path: message`; a missing key is reported at its parent's line.
// - A variant's overrides use the scenario file's own key names, and the resulting scenario
//   is checked by checkScenarioValues with the overridden keys located in the campaign file,
//   so one set of range checks serves both files.
// - Fingerprints are FNV-1a hashes of the YAML re-emitted by yaml-cpp (comments and layout do
//   not count), so reformatting a campaign file does not invalidate its results, while any
//   changed value does.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "riskplan/scenario/text_input.h"
#include "riskplan/scenario/yaml_document.h"
#include "riskplan/core/version.h"
#include "riskplan/core/format.h"
#include "riskplan/eval/campaign.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxEpisodes = 1000000;
constexpr int kMaxSources = 50;
constexpr const char* kTowardsGoal = "towards_goal";

std::string fingerprint(const std::string& text) {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

std::string emit(const YAML::Node& node) {
  YAML::Emitter emitter;
  emitter << node;
  return emitter.c_str();
}

// Location-recording reader of one YAML map (the scenario loader's Section, for campaigns).
class Reader {
 public:
  explicit Reader(CampaignConfig* config) : config_(*config) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw ScenarioError(config_.locate(path), path, message);
  }
  [[noreturn]] void failAt(const YAML::Node& node, const std::string& path,
                           const std::string& message) const {
    throw ScenarioError(locationOf(config_.file, node.Mark()), path, message);
  }
  void record(const std::string& path, const YAML::Node& node) {
    config_.locations[path] = locationOf(config_.file, node.Mark());
  }

  // A map's entries, keys checked against allowed (unknown and duplicate keys are errors).
  std::map<std::string, YAML::Node> section(const YAML::Node& node, const std::string& path,
                                            const std::vector<std::string>& allowed) {
    if (!node.IsMap()) {
      fail(path, "expected a map with keys " + joinNames(allowed) + ", got " + describe(node));
    }
    std::map<std::string, YAML::Node> values;
    for (const auto& entry : node) {
      const YAML::Node key = entry.first;
      if (!key.IsScalar()) failAt(key, path, "keys must be plain names, got " + describe(key));
      const std::string name = key.Scalar();
      const std::string key_path = childPath(path, name);
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string message = "unknown key";
        const std::string closest = closestName(name, allowed);
        if (!closest.empty()) message += " (did you mean '" + closest + "'?)";
        failAt(key, key_path, message + "; allowed keys: " + joinNames(allowed));
      }
      if (values.count(name)) {
        failAt(key, key_path,
               "duplicate key (first written at line " +
                   std::to_string(config_.locate(key_path).line) + ")");
      }
      record(key_path, key);
      values[name] = entry.second;
    }
    return values;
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
    for (std::size_t i = 0; i < 2; ++i) {
      record(elementPath(path, i), node[i]);
      parse(node[i], elementPath(path, i), &(*out)[static_cast<Eigen::Index>(i)]);
    }
  }
  template <typename T>
  bool read(const std::map<std::string, YAML::Node>& s, const std::string& parent,
            const std::string& key, T* out) {
    const auto it = s.find(key);
    if (it == s.end()) return false;
    parse(it->second, childPath(parent, key), out);
    return true;
  }
  template <typename T>
  void readOptional(const std::map<std::string, YAML::Node>& s, const std::string& parent,
                    const std::string& key, std::optional<T>* out) {
    T value{};
    if (read(s, parent, key, &value)) *out = value;
  }
  const YAML::Node& require(const std::map<std::string, YAML::Node>& s, const std::string& parent,
                            const std::string& key, const std::string& why = "") const {
    const auto it = s.find(key);
    if (it == s.end()) {
      throw ScenarioError(config_.locate(parent), childPath(parent, key),
                          "missing required key" + (why.empty() ? "" : " (" + why + ")"));
    }
    return it->second;
  }

  // A number, or {min: a, max: b} to draw it from.
  ValueRange range(const YAML::Node& node, const std::string& path) {
    ValueRange r;
    if (node.IsMap()) {
      const auto s = section(node, path, {"min", "max"});
      parse(require(s, path, "min"), childPath(path, "min"), &r.min);
      parse(require(s, path, "max"), childPath(path, "max"), &r.max);
      if (r.max < r.min) {
        fail(childPath(path, "max"),
             "must be >= min = " + formatNumber(r.min) + ", got " + formatNumber(r.max));
      }
    } else {
      parse(node, path, &r.min);
      r.max = r.min;
    }
    return r;
  }
  // [x, y], or {min: [x, y], max: [x, y]} to draw it from.
  BoxRange box(const YAML::Node& node, const std::string& path) {
    BoxRange b;
    if (node.IsMap()) {
      const auto s = section(node, path, {"min", "max"});
      parse(require(s, path, "min"), childPath(path, "min"), &b.min);
      parse(require(s, path, "max"), childPath(path, "max"), &b.max);
      for (int k = 0; k < 2; ++k) {
        if (b.max[k] < b.min[k]) {
          fail(elementPath(childPath(path, "max"), static_cast<std::size_t>(k)),
               "must be >= min[" + std::to_string(k) + "] = " + formatNumber(b.min[k]) + ", got " +
                   formatNumber(b.max[k]));
        }
      }
    } else {
      parse(node, path, &b.min);
      b.max = b.min;
    }
    return b;
  }

  void parseRoot(const YAML::Node& root);

 private:
  PoseRule parsePose(const std::map<std::string, YAML::Node>& top, const std::string& key);
  HazardRule parseHazard(const YAML::Node& node);
  CampaignVariant parseVariant(const YAML::Node& node, const std::string& path);

  CampaignConfig& config_;
};

void Reader::parseRoot(const YAML::Node& root) {
  record("", root);
  const auto top = section(root, "",
                           {"name", "description", "base_scenario", "episodes", "seed", "max_draws",
                            "start", "goal", "min_distance", "hazard", "oracle", "variants"});
  if (!read(top, "", "name", &config_.name)) config_.name = fs::path(config_.file).stem().string();
  read(top, "", "description", &config_.description);

  std::string base;
  parse(require(top, "", "base_scenario", "the scenario file every episode starts from"),
        "base_scenario", &base);
  if (base.empty()) fail("base_scenario", "must name a scenario file");
  const fs::path resolved = fs::path(base).is_absolute()
                                ? fs::path(base)
                                : (fs::path(config_.file).parent_path() / base).lexically_normal();
  config_.base_scenario_path = resolved.string();
  std::error_code error;
  if (!fs::is_regular_file(resolved, error)) {
    fail("base_scenario", "scenario file not found: " + config_.base_scenario_path);
  }
  config_.base = loadScenario(config_.base_scenario_path);  // its own errors name its lines
  validateScenario(config_.base, buildWorld(config_.base));

  parse(require(top, "", "episodes"), "episodes", &config_.episodes);
  if (config_.episodes < 1 || config_.episodes > kMaxEpisodes) {
    fail("episodes", "must be in [1, " + std::to_string(kMaxEpisodes) + "], got " +
                         std::to_string(config_.episodes));
  }
  read(top, "", "seed", &config_.seed);
  if (read(top, "", "max_draws", &config_.max_draws) && config_.max_draws < 1) {
    fail("max_draws", "must be >= 1, got " + std::to_string(config_.max_draws));
  }
  if (top.count("start")) config_.start = parsePose(top, "start");
  if (top.count("goal")) config_.goal = parsePose(top, "goal");
  if (read(top, "", "min_distance", &config_.min_distance_m) && config_.min_distance_m < 0.0) {
    fail("min_distance", "must be >= 0, got " + formatNumber(config_.min_distance_m));
  }
  if (top.count("hazard")) config_.hazard = parseHazard(top.at("hazard"));
  if (top.count("oracle")) {
    const auto s = section(top.at("oracle"), "oracle",
                           {"spacing", "margin", "noise_ratio", "alpha_margin", "grid_resolution"});
    OracleSettings& o = config_.oracle;
    read(s, "oracle", "spacing", &o.spacing);
    read(s, "oracle", "margin", &o.margin);
    read(s, "oracle", "noise_ratio", &o.noise_ratio);
    read(s, "oracle", "grid_resolution", &o.grid_resolution_m);
    if (read(s, "oracle", "alpha_margin", &o.alpha_margin) &&
        !(o.alpha_margin >= 0.0 && o.alpha_margin < 1.0)) {
      fail("oracle.alpha_margin", "must be in [0, 1), got " + formatNumber(o.alpha_margin));
    }
    for (const auto& [key, value] : {std::pair<const char*, double>{"spacing", o.spacing},
                                     {"margin", o.margin},
                                     {"noise_ratio", o.noise_ratio},
                                     {"grid_resolution", o.grid_resolution_m}}) {
      if (!(value > 0.0)) fail(childPath("oracle", key), "must be > 0, got " + formatNumber(value));
    }
  }

  const YAML::Node& variants = require(top, "", "variants", "the planner settings to compare");
  if (!variants.IsSequence() || variants.size() == 0) {
    fail("variants", "expected a non-empty list of planner variants, got " + describe(variants));
  }
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string path = elementPath("variants", i);
    record(path, variants[i]);
    CampaignVariant variant = parseVariant(variants[i], path);
    for (const CampaignVariant& other : config_.variants) {
      if (other.name == variant.name) {
        fail(childPath(path, "name"), "duplicate variant name '" + variant.name + "'");
      }
    }
    if (variant.kind == VariantKind::kOracle && config_.oracleIndex() >= 0) {
      fail(path, "a campaign has at most one oracle variant");
    }
    config_.variants.push_back(std::move(variant));
  }

  // The episode family: everything but the count, the variants and the labels.
  YAML::Node family(YAML::NodeType::Map);
  for (const auto& [key, value] : top) {
    if (key != "episodes" && key != "variants" && key != "name" && key != "description") {
      family[key] = value;
    }
  }
  std::ifstream base_in(config_.base_scenario_path);
  std::ostringstream base_text;
  base_text << base_in.rdbuf();
  std::string base_canonical;
  try {
    base_canonical = emit(YAML::Load(base_text.str()));
  } catch (const YAML::Exception&) {
    base_canonical = base_text.str();
  }
  config_.family_fingerprint =
      fingerprint(emit(family) + "\n--- base\n" + base_canonical + "\n--- riskplan " +
                  versionString() + "\n--- map\n" + config_.base.map.map_server);
}

PoseRule Reader::parsePose(const std::map<std::string, YAML::Node>& top, const std::string& key) {
  const auto s = section(top.at(key), key, {"position", "heading", "clearance"});
  PoseRule rule;
  rule.position = box(require(s, key, "position"), childPath(key, "position"));
  const WorldBounds& bounds = config_.base.world.bounds;
  const std::string position_path = childPath(key, "position");
  for (int k = 0; k < 2; ++k) {
    if (rule.position.min[k] < bounds.min[k] || rule.position.max[k] > bounds.max[k]) {
      fail(position_path, "the region reaches outside the base scenario's world [" +
                              formatNumber(bounds.min.x()) + ", " + formatNumber(bounds.max.x()) +
                              "] x [" + formatNumber(bounds.min.y()) + ", " +
                              formatNumber(bounds.max.y()) + "]");
    }
  }
  if (s.count("heading")) {
    const std::string path = childPath(key, "heading");
    if (config_.base.robot.type != RobotType::kCar) {
      fail(path, "only a car has a heading (the base scenario's robot is " +
                     toString(config_.base.robot.type) + ")");
    }
    const YAML::Node& node = s.at("heading");
    if (node.IsScalar() && !isQuoted(node) && node.Scalar() == kTowardsGoal) {
      rule.heading_rule = HeadingRule::kTowardsGoal;
    } else if (node.IsScalar() &&
               (isQuoted(node) || !YAML::convert<double>::decode(node, rule.heading.min))) {
      fail(path, std::string("expected a number, {min, max} or ") + kTowardsGoal + ", got " +
                     describe(node));
    } else {
      rule.heading = range(node, path);
      rule.heading_rule = HeadingRule::kRange;
    }
  }
  if (read(s, key, "clearance", &rule.clearance_m) && rule.clearance_m < 0.0) {
    fail(childPath(key, "clearance"), "must be >= 0, got " + formatNumber(rule.clearance_m));
  }
  return rule;
}

HazardRule Reader::parseHazard(const YAML::Node& node) {
  const std::string h = "hazard";
  const auto s = section(node, h,
                         {"sources", "centre", "gain", "width", "phase", "orbit_radius",
                          "max_endpoint_hazard", "near_line"});
  HazardRule rule;
  const HazardSource defaults;
  rule.width.min = rule.width.max = Eigen::Vector2d(defaults.width_x, defaults.width_y);
  if (s.count("sources")) {
    const ValueRange count = range(s.at("sources"), childPath(h, "sources"));
    if (count.min != std::floor(count.min) || count.max != std::floor(count.max)) {
      fail(childPath(h, "sources"), "source counts must be integers");
    }
    rule.min_sources = static_cast<int>(count.min);
    rule.max_sources = static_cast<int>(count.max);
    if (rule.min_sources < 0 || rule.max_sources > kMaxSources) {
      fail(childPath(h, "sources"),
           "source counts must be in [0, " + std::to_string(kMaxSources) + "]");
    }
  }
  rule.centre = box(require(s, h, "centre", "where the sources are drawn"), childPath(h, "centre"));
  if (s.count("gain")) rule.gain = range(s.at("gain"), childPath(h, "gain"));
  if (!(rule.gain.min > 0.0)) fail(childPath(h, "gain"), "gains must be > 0");
  if (s.count("width")) rule.width = box(s.at("width"), childPath(h, "width"));
  if (!(rule.width.min.minCoeff() > 0.0)) fail(childPath(h, "width"), "widths must be > 0");
  if (s.count("phase")) rule.phase = range(s.at("phase"), childPath(h, "phase"));
  if (rule.phase.min < 0.0 || rule.phase.max > 1.0) {
    fail(childPath(h, "phase"), "phases must be in [0, 1]");
  }
  if (s.count("orbit_radius")) {
    rule.orbit_radius = range(s.at("orbit_radius"), childPath(h, "orbit_radius"));
  }
  if (rule.orbit_radius.min < 0.0) fail(childPath(h, "orbit_radius"), "must be >= 0");
  readOptional(s, h, "max_endpoint_hazard", &rule.max_endpoint_hazard);
  if (rule.max_endpoint_hazard && *rule.max_endpoint_hazard < 0.0) {
    fail(childPath(h, "max_endpoint_hazard"), "must be >= 0");
  }
  readOptional(s, h, "near_line", &rule.near_line_m);
  if (rule.near_line_m && !(*rule.near_line_m > 0.0))
    fail(childPath(h, "near_line"), "must be > 0");
  if (rule.near_line_m && rule.max_sources == 0) {
    fail(childPath(h, "near_line"), "needs at least one source (hazard.sources)");
  }
  return rule;
}

bool validName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

CampaignVariant Reader::parseVariant(const YAML::Node& node, const std::string& path) {
  CampaignVariant v;
  v.location = locationOf(config_.file, node.Mark());
  const auto s = section(node, path, {"name", "planner", "risk"});
  parse(require(s, path, "name"), childPath(path, "name"), &v.name);
  if (!validName(v.name)) {
    fail(childPath(path, "name"),
         "variant names use letters, digits, '_', '-' and '.' only, got '" + v.name + "'");
  }
  v.kind = config_.base.planner.type == PlannerKind::kBitStar ? VariantKind::kBitStar
                                                              : VariantKind::kIgpmp2;
  VariantOverrides& o = v.overrides;
  auto note = [&](const std::string& scenario_key, const std::string& campaign_path) {
    v.locations[scenario_key] = config_.locate(campaign_path);
  };
  std::map<std::string, YAML::Node> planner;
  const std::string planner_path = childPath(path, "planner");
  if (s.count("planner")) {
    planner = section(s.at("planner"), planner_path, {"type", "igpmp2", "bitstar"});
    if (planner.count("type")) {
      std::string type;
      parse(planner.at("type"), childPath(planner_path, "type"), &type);
      if (type == "igpmp2") {
        v.kind = VariantKind::kIgpmp2;
      } else if (type == "bitstar") {
        v.kind = VariantKind::kBitStar;
      } else if (type == "oracle") {
        v.kind = VariantKind::kOracle;
      } else {
        fail(childPath(planner_path, "type"),
             "must be one of igpmp2, bitstar, oracle, got '" + type + "'");
      }
    }
  }
  const std::string type_path = childPath(planner_path, "type");
  if (v.kind == VariantKind::kBitStar && config_.base.robot.type != RobotType::kPoint) {
    fail(s.count("planner") ? type_path : path,
         "BIT* plans for the point robot only (the base scenario's robot is " +
             toString(config_.base.robot.type) + ")");
  }
  if (planner.count("igpmp2")) {
    const std::string p = childPath(planner_path, "igpmp2");
    if (v.kind == VariantKind::kBitStar) fail(p, "does not apply to a bitstar variant");
    const auto g = section(planner.at("igpmp2"), p,
                           {"support_states", "qc", "obstacle_sigma", "obstacle_epsilon",
                            "interpolation_points", "max_iterations"});
    readOptional(g, p, "support_states", &o.support_states);
    readOptional(g, p, "qc", &o.qc);
    readOptional(g, p, "obstacle_sigma", &o.obstacle_sigma);
    readOptional(g, p, "obstacle_epsilon", &o.obstacle_epsilon);
    readOptional(g, p, "interpolation_points", &o.interpolation_points);
    readOptional(g, p, "max_iterations", &o.igpmp2_max_iterations);
    for (const auto& [key, value] : g) note("planner.igpmp2." + key, childPath(p, key));
  }
  if (planner.count("bitstar")) {
    const std::string p = childPath(planner_path, "bitstar");
    if (v.kind != VariantKind::kBitStar) fail(p, "applies to bitstar variants only");
    const auto b = section(
        planner.at("bitstar"), p,
        {"budget_s", "max_iterations", "edge_resolution", "trigger_beta", "samples_per_batch"});
    readOptional(b, p, "budget_s", &o.bitstar_budget_s);
    readOptional(b, p, "max_iterations", &o.bitstar_max_iterations);
    readOptional(b, p, "edge_resolution", &o.bitstar_edge_resolution);
    readOptional(b, p, "trigger_beta", &o.bitstar_trigger_beta);
    readOptional(b, p, "samples_per_batch", &o.bitstar_samples_per_batch);
    for (const auto& [key, value] : b) note("planner.bitstar." + key, childPath(p, key));
  }
  if (planner.count("type")) {
    note("planner.type", type_path);
    note("planner", planner_path);
  }
  if (s.count("risk")) {
    const std::string p = childPath(path, "risk");
    const auto r =
        section(s.at("risk"), p, {"enabled", "metric", "beta", "gamma", "gradient", "sigma"});
    if (v.kind == VariantKind::kOracle) {
      for (const char* key : {"enabled", "metric", "beta", "gradient"}) {
        if (r.count(key)) {
          fail(childPath(p, key),
               "does not apply to the oracle: it plans with the expectation of the true field");
        }
      }
    }
    readOptional(r, p, "enabled", &o.risk_enabled);
    if (r.count("metric")) {
      std::string text;
      parse(r.at("metric"), childPath(p, "metric"), &text);
      try {
        o.metric = parseRiskMetricKind(text);
      } catch (const std::invalid_argument& e) {
        fail(childPath(p, "metric"), e.what());
      }
    }
    readOptional(r, p, "beta", &o.beta);
    readOptional(r, p, "gamma", &o.gamma);
    if (r.count("gradient")) {
      std::string text;
      parse(r.at("gradient"), childPath(p, "gradient"), &text);
      if (text == "exact") {
        o.gradient = RiskGradientForm::kExact;
      } else if (text == "conservative") {
        o.gradient = RiskGradientForm::kConservative;
      } else {
        fail(childPath(p, "gradient"), "must be one of exact, conservative, got '" + text + "'");
      }
    }
    readOptional(r, p, "sigma", &o.risk_sigma);
    for (const auto& [key, value] : r) note("risk." + key, childPath(p, key));
  }
  v.fingerprint = fingerprint(emit(node));
  return v;
}

}  // namespace

std::string toString(VariantKind kind) {
  switch (kind) {
    case VariantKind::kIgpmp2:
      return "igpmp2";
    case VariantKind::kBitStar:
      return "bitstar";
    case VariantKind::kOracle:
      return "oracle";
  }
  return "unknown";
}

SourceLocation CampaignConfig::locate(const std::string& key_path) const {
  std::string path = key_path;
  while (true) {
    const auto it = locations.find(path);
    if (it != locations.end()) return it->second;
    if (path.empty()) return {file, 0, 0};
    const std::size_t cut = path.find_last_of(".[");
    path = cut == std::string::npos ? "" : path.substr(0, cut);
  }
}

int CampaignConfig::oracleIndex() const {
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if (variants[i].kind == VariantKind::kOracle) return static_cast<int>(i);
  }
  return -1;
}

CampaignConfig loadCampaign(const std::string& path) {
  CampaignConfig config;
  config.file = path;
  const std::string text = readConfigText(path, "campaign file");
  checkYamlShape(path, text);
  Reader(&config).parseRoot(
      loadOneYamlDocument(path, text, "campaign file", "base_scenario, episodes and variants"));

  // Every variant's scenario must pass the scenario checks; errors in overridden keys point
  // at the campaign file.
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    try {
      const Scenario scenario = variantScenario(config, config.base, v);
      if (config.variants[v].kind == VariantKind::kBitStar &&
          scenario.planner.bitstar.max_iterations <= 0) {
        throw ScenarioError(config.variants[v].location,
                            "variants[" + std::to_string(v) + "].planner.bitstar.max_iterations",
                            "a BIT* variant needs an iteration cap (> 0) so that its runs are "
                            "reproducible; with a time budget alone they depend on machine speed");
      }
    } catch (const ScenarioError& e) {
      if (e.location().file == config.file && e.keyPath().rfind("variants", 0) != 0) {
        throw ScenarioError(e.location(), "variants[" + std::to_string(v) + "]." + e.keyPath(),
                            e.message());
      }
      throw;
    }
  }
  return config;
}

}  // namespace riskplan
