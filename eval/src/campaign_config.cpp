// Campaign file loader (docs/campaigns.md).
//
// Decisions:
// - Strict by yaml_reader.h, the reader every loader shares: unknown and duplicate keys,
//   wrong types, quoted numbers and non-finite values are errors reported as
//   `file:line:col: key.path: message`; a missing key is reported at its parent's line.
// - A variant's `planner:` and `risk:` are read by the scenario file's own section readers
//   (scenario_sections.h) over the base scenario's, and the resulting scenario is checked by
//   checkScenarioValues with the written keys located in the campaign file, so one reader and
//   one set of range checks serve both files.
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
#include <string>
#include <utility>

#include "riskplan/scenario/text_input.h"
#include "riskplan/scenario/scenario_sections.h"
#include "riskplan/scenario/yaml_reader.h"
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

// The campaign file's reader: yaml_reader.h's strict reading, plus the {min, max} ranges.
class Reader : public YamlReader {
 public:
  explicit Reader(CampaignConfig* config)
      : YamlReader(config->file, &config->locations), config_(*config) {}

  // A number, or {min: a, max: b} to draw it from.
  ValueRange range(const YAML::Node& node, const std::string& path) {
    ValueRange r;
    if (node.IsMap()) {
      const auto s = section(node, path, {"min", "max"});
      parse(s.require("min"), childPath(path, "min"), &r.min);
      parse(s.require("max"), childPath(path, "max"), &r.max);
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
      parse(s.require("min"), childPath(path, "min"), &b.min);
      parse(s.require("max"), childPath(path, "max"), &b.max);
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
  PoseRule parsePose(const YamlSection& top, const std::string& key);
  HazardRule parseHazard(const YAML::Node& node);
  CampaignVariant parseVariant(const YAML::Node& node, const std::string& path);

  CampaignConfig& config_;
};

void Reader::parseRoot(const YAML::Node& root) {
  record("", root);
  const auto top = section(root, "",
                           {"name", "description", "base_scenario", "episodes", "seed", "max_draws",
                            "start", "goal", "min_distance", "hazard", "oracle", "variants"});
  if (!top.read("name", &config_.name)) config_.name = fs::path(config_.file).stem().string();
  top.read("description", &config_.description);

  std::string base;
  parse(top.require("base_scenario", "the scenario file every episode starts from"),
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

  parse(top.require("episodes"), "episodes", &config_.episodes);
  if (config_.episodes < 1 || config_.episodes > kMaxEpisodes) {
    fail("episodes", "must be in [1, " + std::to_string(kMaxEpisodes) + "], got " +
                         std::to_string(config_.episodes));
  }
  top.read("seed", &config_.seed);
  if (top.read("max_draws", &config_.max_draws) && config_.max_draws < 1) {
    fail("max_draws", "must be >= 1, got " + std::to_string(config_.max_draws));
  }
  if (top.has("start")) config_.start = parsePose(top, "start");
  if (top.has("goal")) config_.goal = parsePose(top, "goal");
  if (top.read("min_distance", &config_.min_distance_m) && config_.min_distance_m < 0.0) {
    fail("min_distance", "must be >= 0, got " + formatNumber(config_.min_distance_m));
  }
  if (top.has("hazard")) config_.hazard = parseHazard(top.get("hazard"));
  if (top.has("oracle")) {
    const auto s = section(top.get("oracle"), "oracle",
                           {"spacing", "margin", "noise_ratio", "alpha_margin", "grid_resolution"});
    OracleSettings& o = config_.oracle;
    s.read("spacing", &o.spacing);
    s.read("margin", &o.margin);
    s.read("noise_ratio", &o.noise_ratio);
    s.read("grid_resolution", &o.grid_resolution_m);
    if (s.read("alpha_margin", &o.alpha_margin) &&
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

  const YAML::Node& variants = top.require("variants", "the planner settings to compare");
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
  std::vector<std::string> keys = top.keys();
  std::sort(keys.begin(), keys.end());  // key order, as the fingerprints have always been made
  for (const std::string& key : keys) {
    if (key != "episodes" && key != "variants" && key != "name" && key != "description") {
      family[key] = top.get(key);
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

PoseRule Reader::parsePose(const YamlSection& top, const std::string& key) {
  const auto s = section(top.get(key), key, {"position", "heading", "clearance"});
  PoseRule rule;
  rule.position = box(s.require("position"), childPath(key, "position"));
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
  if (s.has("heading")) {
    const std::string path = childPath(key, "heading");
    if (config_.base.robot.type != RobotType::kCar) {
      fail(path, "only a car has a heading (the base scenario's robot is " +
                     toString(config_.base.robot.type) + ")");
    }
    const YAML::Node& node = s.get("heading");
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
  if (s.read("clearance", &rule.clearance_m) && rule.clearance_m < 0.0) {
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
  if (s.has("sources")) {
    const ValueRange count = range(s.get("sources"), childPath(h, "sources"));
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
  rule.centre = box(s.require("centre", "where the sources are drawn"), childPath(h, "centre"));
  if (s.has("gain")) rule.gain = range(s.get("gain"), childPath(h, "gain"));
  if (!(rule.gain.min > 0.0)) fail(childPath(h, "gain"), "gains must be > 0");
  if (s.has("width")) rule.width = box(s.get("width"), childPath(h, "width"));
  if (!(rule.width.min.minCoeff() > 0.0)) fail(childPath(h, "width"), "widths must be > 0");
  if (s.has("phase")) rule.phase = range(s.get("phase"), childPath(h, "phase"));
  if (rule.phase.min < 0.0 || rule.phase.max > 1.0) {
    fail(childPath(h, "phase"), "phases must be in [0, 1]");
  }
  if (s.has("orbit_radius")) {
    rule.orbit_radius = range(s.get("orbit_radius"), childPath(h, "orbit_radius"));
  }
  if (rule.orbit_radius.min < 0.0) fail(childPath(h, "orbit_radius"), "must be >= 0");
  s.read("max_endpoint_hazard", &rule.max_endpoint_hazard);
  if (rule.max_endpoint_hazard && *rule.max_endpoint_hazard < 0.0) {
    fail(childPath(h, "max_endpoint_hazard"), "must be >= 0");
  }
  s.read("near_line", &rule.near_line_m);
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
  const YamlSection s = section(node, path, {"name", "planner", "risk", "gp"});
  s.readRequired("name", &v.name);
  if (!validName(v.name)) {
    fail(s.path("name"),
         "variant names use letters, digits, '_', '-' and '.' only, got '" + v.name + "'");
  }
  const Scenario& base = config_.base;
  v.kind = base.planner.type == PlannerKind::kBitStar  ? VariantKind::kBitStar
           : base.planner.type == PlannerKind::kHybrid ? VariantKind::kHybrid
                                                       : VariantKind::kIgpmp2;
  v.planner = base.planner;
  v.risk = base.risk;
  const std::string planner_path = s.path("planner");
  const std::string type_path = childPath(planner_path, "type");
  auto written = [&](const std::string& campaign_path) {
    return config_.locations.count(campaign_path) > 0;
  };
  if (s.has("risk")) {
    // α, α_plan and the check's span are the mission's, the same for every variant.
    readRiskSection(this, s.get("risk"), s.path("risk"), &v.risk,
                    {"enabled", "metric", "beta", "gamma", "gradient", "sigma", "mode",
                     "forecast_bias_window", "growth_forecast_floor", "stop_evidence"});
  }
  if (s.has("gp")) {
    // The belief's prior: cautious and optimistic mode need different signal variances.
    const YamlSection gp = section(s.get("gp"), s.path("gp"), {"signal_variance"});
    double signal_variance = 0.0;
    if (gp.read("signal_variance", &signal_variance)) v.signal_variance = signal_variance;
  }
  if (s.has("planner")) {
    const std::string type =
        readPlannerSection(this, s.get("planner"), planner_path, &v.planner, {"oracle"});
    if (type == "oracle") v.kind = VariantKind::kOracle;
    if (type == "bitstar") v.kind = VariantKind::kBitStar;
    if (type == "igpmp2") v.kind = VariantKind::kIgpmp2;
    if (type == "hybrid") v.kind = VariantKind::kHybrid;
  }
  if (v.kind == VariantKind::kBitStar && base.robot.type != RobotType::kPoint) {
    fail(s.has("planner") ? type_path : path,
         "BIT* plans for the point robot only (the base scenario's robot is " +
             toString(base.robot.type) + ")");
  }
  const std::string igpmp2_path = childPath(planner_path, "igpmp2");
  const std::string bitstar_path = childPath(planner_path, "bitstar");
  if (written(igpmp2_path) && v.kind == VariantKind::kBitStar) {
    fail(igpmp2_path, "does not apply to a bitstar variant");
  }
  if (written(bitstar_path) && v.kind != VariantKind::kBitStar) {
    fail(bitstar_path, "applies to bitstar variants only");
  }
  const std::string hybrid_path = childPath(planner_path, "hybrid");
  if (written(hybrid_path) && v.kind != VariantKind::kHybrid) {
    fail(hybrid_path, "applies to hybrid variants only");
  }
  const std::string risk_path = s.path("risk");
  if (v.kind == VariantKind::kOracle) {
    // variantScenario sets the oracle's metric and makes it optimistic whatever is written,
    // and its plan check makes no slope forecast on the truth: refuse these, do not ignore them.
    constexpr const char* kExpectation = "it plans with the expectation of the true field";
    const std::pair<const char*, const char*> refused[] = {
        {"enabled", kExpectation},
        {"metric", kExpectation},
        {"beta", kExpectation},
        {"gradient", kExpectation},
        {"mode", "it plans once on the true field and is never cautious"},
        {"growth_forecast_floor", "its plan check makes no slope forecast on the truth"},
        {"stop_evidence", "it knows the truth everywhere, so no stopping point lacks evidence"}};
    for (const auto& [key, why] : refused) {
      if (written(childPath(risk_path, key))) {
        fail(childPath(risk_path, key), std::string("does not apply to the oracle: ") + why);
      }
    }
  }
  // β′ follows a new β unless someone wrote it, as in a scenario file.
  if (written(childPath(risk_path, "beta")) && !written(childPath(bitstar_path, "trigger_beta")) &&
      !base.locations.count("planner.bitstar.trigger_beta")) {
    v.planner.bitstar.trigger_beta = kDefaultTriggerBetaFraction * v.risk.cost.beta;
  }
  // Every key the variant wrote, as the scenario key it sets → its campaign line.
  const std::string prefix = path + ".";
  for (const auto& [campaign_path, where] : config_.locations) {
    if (campaign_path.rfind(prefix, 0) != 0) continue;
    const std::string scenario_key = campaign_path.substr(prefix.size());
    if (scenario_key == "name") continue;
    v.locations[scenario_key] = where;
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
    case VariantKind::kHybrid:
      return "hybrid";
    case VariantKind::kOracle:
      return "oracle";
  }
  return "unknown";
}

SourceLocation CampaignConfig::locate(const std::string& key_path) const {
  return locateKey(file, locations, key_path);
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
