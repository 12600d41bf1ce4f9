// Campaign episodes: the randomised scenario of an episode, a variant's scenario, the oracle,
// and one (episode, variant) run as a CSV row.
//
// Decisions:
// - Random numbers come from std::mt19937_64 turned into doubles by hand ((x >> 11)·2⁻⁵³)
//   rather than std::uniform_real_distribution, whose algorithm the standard leaves to the
//   library: the same campaign file then draws the same episodes with any standard library.
// - A rejected draw is redrawn whole (start, goal and sources), and every draw consumes the
//   same numbers whatever is rejected, so episode i depends on (seed, i) and the rules only.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>

#include "riskplan/core/format.h"
#include "riskplan/core/collision_checker.h"
#include "riskplan/eval/campaign.h"
#include "campaign_internal.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

// SplitMix64's finaliser: a bijective mix, so distinct (seed, episode) give distinct streams.
std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // [0, 1)
    return lo + (hi - lo) * u;
  }
  double uniform(const ValueRange& r) { return uniform(r.min, r.max); }
  Eigen::Vector2d uniform(const BoxRange& b) {
    const double x = uniform(b.min.x(), b.max.x());
    const double y = uniform(b.min.y(), b.max.y());
    return {x, y};
  }
  int uniformInt(int lo, int hi) {
    const double u = uniform(0.0, 1.0);
    return std::min(hi, lo + static_cast<int>(std::floor(u * (hi - lo + 1))));
  }

 private:
  std::mt19937_64 rng_;
};

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double s = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// Replaces the recorded locations of key (and everything under it) by one location.
void relocate(Scenario* scenario, const std::string& key, const SourceLocation& where) {
  auto& locations = scenario->locations;
  for (auto it = locations.begin(); it != locations.end();) {
    const std::string& path = it->first;
    const bool under =
        path == key || (path.size() > key.size() && path.compare(0, key.size(), key) == 0 &&
                        (path[key.size()] == '.' || path[key.size()] == '['));
    it = under ? locations.erase(it) : std::next(it);
  }
  locations[key] = where;
}


// ---- CSV ----

std::string formatExact(double value) {
  return std::isnan(value) ? "" : formatNumber(value);  // an empty cell for "not measured"
}

std::string quoteField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return quoted + "\"";
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) throw std::invalid_argument("unterminated quoted field");
  return fields;
}

class FieldReader {
 public:
  FieldReader(const std::string& line, std::size_t expected) : fields_(splitCsv(line)) {
    if (fields_.size() != expected) {
      throw std::invalid_argument("expected " + std::to_string(expected) + " fields, got " +
                                  std::to_string(fields_.size()));
    }
  }
  const std::string& text() { return fields_.at(next_++); }
  double number() {
    const std::string& s = text();
    if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
    char* end = nullptr;
    const double value = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) throw std::invalid_argument("not a number: '" + s + "'");
    return value;
  }
  long long integer() {
    const std::string& s = text();
    char* end = nullptr;
    const long long value = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size()) {
      throw std::invalid_argument("not an integer: '" + s + "'");
    }
    return value;
  }
  std::uint64_t unsignedInteger() {
    const std::string& s = text();
    char* end = nullptr;
    const unsigned long long value = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size()) {
      throw std::invalid_argument("not an unsigned integer: '" + s + "'");
    }
    return value;
  }
  bool flag() {
    const std::string& s = text();
    if (s != "0" && s != "1") throw std::invalid_argument("not 0 or 1: '" + s + "'");
    return s == "1";
  }

 private:
  std::vector<std::string> fields_;
  std::size_t next_ = 0;
};

const std::vector<std::string> kEpisodeColumns = {"episode",
                                                  "variant",
                                                  "planner",
                                                  "seed",
                                                  "num_sources",
                                                  "start_x",
                                                  "start_y",
                                                  "start_heading",
                                                  "goal_x",
                                                  "goal_y",
                                                  "goal_heading",
                                                  "success",
                                                  "goal_reached",
                                                  "collision_free",
                                                  "exceeded_alpha",
                                                  "max_true_hazard",
                                                  "integrated_true_hazard",
                                                  "length_above_alpha_m",
                                                  "path_length_m",
                                                  "path_length_ratio",
                                                  "time_to_goal_s",
                                                  "min_clearance_m",
                                                  "final_goal_distance_m",
                                                  "max_tracking_error_m",
                                                  "steps",
                                                  "replans",
                                                  "failed_replans",
                                                  "triggers",
                                                  "num_samples",
                                                  "error",
                                                  "verdict",
                                                  "verdict_reason",
                                                  "plan_time_median_ms",
                                                  "plan_time_p95_ms",
                                                  "plan_time_max_ms",
                                                  "first_plan_ms",
                                                  "wall_time_s"};

const std::vector<std::string> kStepColumns = {
    "episode",     "variant",     "step",          "t_s",         "num_samples",
    "replanned",   "triggered",   "plan_usable",   "status",      "rejected_by",
    "true_hazard", "max_plan_risk", "executed_plan_risk", "planning_time_ms",
    "global_search", "global_search_ms"};

std::string join(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
  return line;
}

std::string flag(bool value) { return value ? "1" : "0"; }

}  // namespace

const std::vector<std::string> kCampaignTimingColumns = {"plan_time_median_ms", "plan_time_p95_ms",
                                                         "plan_time_max_ms",    "first_plan_ms",
                                                         "wall_time_s",         "planning_time_ms",
                                                         "global_search_ms"};

std::string campaignEpisodeHeader() { return join(kEpisodeColumns); }
std::string campaignStepHeader() { return join(kStepColumns); }

std::string toCsv(const CampaignEpisodeRow& r) {
  return join({std::to_string(r.episode),
               r.variant,
               r.planner,
               std::to_string(r.seed),
               std::to_string(r.num_sources),
               formatExact(r.start.x()),
               formatExact(r.start.y()),
               formatExact(r.start_heading_rad),
               formatExact(r.goal.x()),
               formatExact(r.goal.y()),
               formatExact(r.goal_heading_rad),
               flag(r.success),
               flag(r.goal_reached),
               flag(r.collision_free),
               flag(r.exceeded_alpha),
               formatExact(r.max_true_hazard),
               formatExact(r.integrated_true_hazard),
               formatExact(r.length_above_alpha_m),
               formatExact(r.path_length_m),
               formatExact(r.path_length_ratio),
               formatExact(r.time_to_goal_s),
               formatExact(r.min_clearance_m),
               formatExact(r.final_goal_distance_m),
               formatExact(r.max_tracking_error_m),
               std::to_string(r.steps),
               std::to_string(r.replans),
               std::to_string(r.failed_replans),
               std::to_string(r.triggers),
               std::to_string(r.num_samples),
               quoteField(r.error),
               r.verdict,
               quoteField(r.verdict_reason),
               formatExact(r.plan_time_median_ms),
               formatExact(r.plan_time_p95_ms),
               formatExact(r.plan_time_max_ms),
               formatExact(r.first_plan_ms),
               formatExact(r.wall_time_s)});
}

std::string toCsv(const CampaignStepRow& r) {
  return join({std::to_string(r.episode), r.variant, std::to_string(r.step), formatExact(r.t_s),
               std::to_string(r.num_samples), flag(r.replanned), flag(r.triggered),
               flag(r.plan_usable), r.status, r.rejected_by, formatExact(r.true_hazard),
               formatExact(r.max_plan_risk), formatExact(r.executed_plan_risk),
               formatExact(r.planning_time_ms), r.global_search, formatExact(r.global_search_ms)});
}

CampaignEpisodeRow parseEpisodeRow(const std::string& line) {
  FieldReader f(line, kEpisodeColumns.size());
  CampaignEpisodeRow r;
  r.episode = static_cast<int>(f.integer());
  r.variant = f.text();
  r.planner = f.text();
  r.seed = f.unsignedInteger();
  r.num_sources = static_cast<int>(f.integer());
  r.start.x() = f.number();
  r.start.y() = f.number();
  r.start_heading_rad = f.number();
  r.goal.x() = f.number();
  r.goal.y() = f.number();
  r.goal_heading_rad = f.number();
  r.success = f.flag();
  r.goal_reached = f.flag();
  r.collision_free = f.flag();
  r.exceeded_alpha = f.flag();
  r.max_true_hazard = f.number();
  r.integrated_true_hazard = f.number();
  r.length_above_alpha_m = f.number();
  r.path_length_m = f.number();
  r.path_length_ratio = f.number();
  r.time_to_goal_s = f.number();
  r.min_clearance_m = f.number();
  r.final_goal_distance_m = f.number();
  r.max_tracking_error_m = f.number();
  r.steps = static_cast<int>(f.integer());
  r.replans = static_cast<int>(f.integer());
  r.failed_replans = static_cast<int>(f.integer());
  r.triggers = static_cast<int>(f.integer());
  r.num_samples = static_cast<std::size_t>(f.unsignedInteger());
  r.error = f.text();
  r.verdict = f.text();
  r.verdict_reason = f.text();
  r.plan_time_median_ms = f.number();
  r.plan_time_p95_ms = f.number();
  r.plan_time_max_ms = f.number();
  r.first_plan_ms = f.number();
  r.wall_time_s = f.number();
  return r;
}

CampaignStepRow parseStepRow(const std::string& line) {
  FieldReader f(line, kStepColumns.size());
  CampaignStepRow r;
  r.episode = static_cast<int>(f.integer());
  r.variant = f.text();
  r.step = static_cast<int>(f.integer());
  r.t_s = f.number();
  r.num_samples = static_cast<std::size_t>(f.unsignedInteger());
  r.replanned = f.flag();
  r.triggered = f.flag();
  r.plan_usable = f.flag();
  r.status = f.text();
  r.rejected_by = f.text();
  r.true_hazard = f.number();
  r.max_plan_risk = f.number();
  r.executed_plan_risk = f.number();
  r.planning_time_ms = f.number();
  r.global_search = f.text();
  r.global_search_ms = f.number();
  return r;
}

std::vector<EpisodeDraw> drawEpisodes(const CampaignConfig& config,
                                      const std::vector<int>& episodes) {
  const Scenario& base = config.base;
  const World world = buildWorld(base);
  const RobotModel robot = buildRobot(base);
  const CollisionChecker checker(world);
  const bool drawn = config.start || config.goal || config.hazard;
  const double max_endpoint = config.hazard && config.hazard->max_endpoint_hazard
                                  ? *config.hazard->max_endpoint_hazard
                                  : 0.5 * base.risk.cost.alpha;

  auto poseProblem = [&](const ScenarioPose& pose, const std::optional<PoseRule>& rule,
                         const char* what) -> std::string {
    const CollisionReport report = checker.check(robot, {toConfiguration(pose, robot.type())});
    if (!world.bounds.contains(pose.position) || !report.inside_bounds) {
      return std::string(what) + " outside the world";
    }
    if (!report.collision_free) return std::string(what) + " overlaps an obstacle";
    if (rule && report.min_clearance < rule->clearance_m) {
      return std::string(what) + " closer than " + formatMeasure(rule->clearance_m) +
             " m to an obstacle";
    }
    return {};
  };

  std::vector<EpisodeDraw> draws;
  for (const int episode : episodes) {
    const std::uint64_t stream =
        mix64(mix64(config.seed) ^ mix64(static_cast<std::uint64_t>(episode) + 1));
    Draw draw(stream);
    auto drawPose = [&](const std::optional<PoseRule>& rule, const ScenarioPose& fallback) {
      ScenarioPose pose = fallback;
      if (!rule) return pose;
      pose.position = draw.uniform(rule->position);
      const double heading = draw.uniform(rule->heading);  // drawn always: a fixed layout
      if (rule->heading_rule == HeadingRule::kRange) pose.heading_rad = heading;
      return pose;
    };

    std::map<std::string, int> rejections;
    bool found = false;
    for (int attempt = 0; attempt < config.max_draws && !found; ++attempt) {
      EpisodeDraw d;
      d.episode = episode;
      d.start = drawPose(config.start, base.start);
      d.goal = drawPose(config.goal, base.goal);
      const Eigen::Vector2d line = d.goal.position - d.start.position;
      const double towards = std::atan2(line.y(), line.x());
      if (config.start && config.start->heading_rule == HeadingRule::kTowardsGoal) {
        d.start.heading_rad = towards;
      }
      if (config.goal && config.goal->heading_rule == HeadingRule::kTowardsGoal) {
        d.goal.heading_rad = towards;
      }
      d.hazard_sources = base.hazard_sources;
      if (base.hazard_prior_sample) {  // a fresh draw of the prior field per episode and attempt
        d.prior_sample = base.hazard_prior_sample;
        d.prior_sample->seed = mix64(stream ^ (0x9E37u + static_cast<std::uint64_t>(attempt)));
      }
      if (config.hazard) {
        const HazardRule& h = *config.hazard;
        d.hazard_sources.clear();
        const int count = draw.uniformInt(h.min_sources, h.max_sources);
        for (int k = 0; k < count; ++k) {
          HazardSource source;
          source.centre = draw.uniform(h.centre);
          source.gain = draw.uniform(h.gain);
          const Eigen::Vector2d width = draw.uniform(h.width);
          source.width_x = width.x();
          source.width_y = width.y();
          source.phase = draw.uniform(h.phase);
          source.orbit_radius = draw.uniform(h.orbit_radius);
          d.hazard_sources.push_back(source);
        }
      }

      std::string problem;
      if (line.norm() < config.min_distance_m) problem = "start and goal closer than min_distance";
      if (problem.empty()) problem = poseProblem(d.start, config.start, "start");
      if (problem.empty()) problem = poseProblem(d.goal, config.goal, "goal");
      if (problem.empty() && (drawn || d.prior_sample)) {
        const HazardField field(d.hazard_sources, d.prior_sample);
        if (field.value(d.start.position) > max_endpoint ||
            field.value(d.goal.position) > max_endpoint) {
          problem = "hazard at the start or goal above " + formatMeasure(max_endpoint);
        }
      }
      if (problem.empty() && config.hazard && config.hazard->near_line_m) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const HazardSource& source : d.hazard_sources) {
          nearest =
              std::min(nearest, segmentDistance(source.peak(), d.start.position, d.goal.position));
        }
        if (nearest > *config.hazard->near_line_m) {
          problem = "no source peak near the start-goal line";
        }
      }
      if (!problem.empty()) {
        ++rejections[problem];
        continue;
      }
      d.seed = mix64(stream ^ 0x5EEDu);
      draws.push_back(std::move(d));
      found = true;
    }
    if (found) continue;
    std::string reasons;
    for (const auto& [reason, count] : rejections) {
      reasons += (reasons.empty() ? "" : "; ") + reason + " (" + std::to_string(count) + "x)";
    }
    throw ScenarioError(config.locate(""), "",
                        "episode " + std::to_string(episode) + ": no draw in " +
                            std::to_string(config.max_draws) +
                            " attempts satisfies the start/goal/hazard rules (" + reasons +
                            "); widen the regions or relax the limits");
  }
  return draws;
}

Scenario episodeScenario(const CampaignConfig& config, const EpisodeDraw& draw) {
  Scenario s = config.base;
  s.start = draw.start;
  s.goal = draw.goal;
  s.hazard_sources = draw.hazard_sources;
  s.hazard_prior_sample = draw.prior_sample;
  s.seed = draw.seed;
  s.name = config.name + "-" + std::to_string(draw.episode);
  if (config.start) relocate(&s, "start", config.locate("start"));
  if (config.goal) relocate(&s, "goal", config.locate("goal"));
  if (config.hazard) relocate(&s, "hazard", config.locate("hazard"));
  checkScenarioValues(s);
  return s;
}

Scenario episodeScenario(const CampaignConfig& config, int episode) {
  return episodeScenario(config, drawEpisodes(config, {episode}).front());
}

Scenario variantScenario(const CampaignConfig& config, const Scenario& episode_scenario,
                         std::size_t variant) {
  const CampaignVariant& v = config.variants.at(variant);
  Scenario s = episode_scenario;
  s.planner = v.planner;
  s.risk = v.risk;
  if (v.signal_variance) s.gp.hyperparameters.signal_variance = *v.signal_variance;
  s.planner.type = v.kind == VariantKind::kBitStar  ? PlannerKind::kBitStar
                   : v.kind == VariantKind::kHybrid ? PlannerKind::kHybrid
                                                    : PlannerKind::kIgpmp2;
  if (v.kind == VariantKind::kOracle) {
    s.risk.enabled = true;
    s.risk.cost.metric = RiskMetricKind::kExpectation;
    s.risk.cautious = false;  // the oracle plans once on the truth: nothing to certify
  }
  for (const auto& [key, where] : v.locations) relocate(&s, key, where);
  checkScenarioValues(s);
  return s;
}

namespace campaign_detail {

// runCampaignEpisode on an episode already drawn (runCampaign draws them up front).
CampaignRun runDrawnEpisode(const CampaignConfig& config, const EpisodeDraw& draw,
                            std::size_t variant) {
  const auto started = std::chrono::steady_clock::now();
  const CampaignVariant& v = config.variants.at(variant);
  const int episode = draw.episode;
  CampaignRun run;
  CampaignEpisodeRow& row = run.row;
  row.episode = episode;
  row.variant = v.name;
  row.planner = toString(v.kind);
  row.seed = draw.seed;
  row.num_sources = static_cast<int>(draw.hazard_sources.size());
  row.start = draw.start.position;
  row.goal = draw.goal.position;
  row.start_heading_rad = draw.start.heading_rad;
  row.goal_heading_rad = draw.goal.heading_rad;
  try {
    const Scenario scenario = variantScenario(config, episodeScenario(config, draw), variant);
    const EpisodeResult result = v.kind == VariantKind::kOracle
                                     ? runOracleEpisode(scenario, config.oracle)
                                     : runScenario(scenario);
    const EpisodeMetrics& m = result.metrics;
    row.goal_reached = m.goal_reached;
    row.collision_free = m.collision_free;
    row.exceeded_alpha = m.max_true_hazard > scenario.risk.cost.alpha;
    row.success = row.goal_reached && row.collision_free && !row.exceeded_alpha;
    row.max_true_hazard = m.max_true_hazard;
    row.integrated_true_hazard = m.integrated_true_hazard;
    row.length_above_alpha_m = m.length_above_alpha_m;
    row.path_length_m = m.path_length_m;
    row.time_to_goal_s = m.time_to_goal_s;
    row.min_clearance_m = m.min_clearance_m;
    row.final_goal_distance_m = m.final_goal_distance_m;
    row.max_tracking_error_m = m.max_tracking_error_m;
    row.steps = m.steps;
    row.replans = m.replans;
    row.failed_replans = m.failed_replans;
    row.verdict = m.verdict;
    row.verdict_reason = m.verdict_reason;
    row.triggers = m.triggers;
    row.num_samples = m.num_samples;
    std::vector<double> plan_ms;
    for (const StepRecord& r : result.steps) {
      CampaignStepRow step;
      step.episode = episode;
      step.variant = v.name;
      step.step = r.step;
      step.t_s = r.state.t;
      step.num_samples = r.num_samples;
      step.replanned = r.update.replanned;
      step.triggered = r.update.replan_trigger.has_value();
      step.plan_usable = r.update.plan_usable;
      step.true_hazard = r.true_hazard;
      step.max_plan_risk = r.max_plan_risk;
      step.status = toString(r.status);
      step.rejected_by = toString(r.rejected_by);
      step.executed_plan_risk = r.executed_plan_risk;
      step.planning_time_ms = 1e3 * r.update.planning_time_s;
      if (r.update.global_search) {
        step.global_search = r.update.global_search->trigger;
        step.global_search_ms = 1e3 * r.update.global_search->time_s;
      }
      if (step.replanned) plan_ms.push_back(step.planning_time_ms);
      if (r.step == 0) row.first_plan_ms = step.planning_time_ms;
      run.steps.push_back(step);
    }
    row.plan_time_median_ms = percentile(plan_ms, 0.5);
    row.plan_time_p95_ms = percentile(plan_ms, 0.95);
    row.plan_time_max_ms =
        plan_ms.empty() ? 0.0 : *std::max_element(plan_ms.begin(), plan_ms.end());
  } catch (const std::exception& e) {
    // Keep the episode's identity, reset every result to its default (a failed run).
    CampaignEpisodeRow failed;
    failed.episode = row.episode;
    failed.variant = row.variant;
    failed.planner = row.planner;
    failed.seed = row.seed;
    failed.num_sources = row.num_sources;
    failed.start = row.start;
    failed.goal = row.goal;
    failed.start_heading_rad = row.start_heading_rad;
    failed.goal_heading_rad = row.goal_heading_rad;
    failed.error = *e.what() ? e.what() : "unknown error";
    row = failed;
    run.steps.clear();
  }
  row.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return run;
}

}  // namespace campaign_detail

CampaignRun runCampaignEpisode(const CampaignConfig& config, int episode, std::size_t variant) {
  return campaign_detail::runDrawnEpisode(config, drawEpisodes(config, {episode}).front(), variant);
}

}  // namespace riskplan
