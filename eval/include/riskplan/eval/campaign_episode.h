#pragma once
// One campaign episode: its draw (start, goal, sources), its scenario per variant, the run, and
// the CSV rows (episodes.csv, steps.csv) it leaves.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/eval/campaign_config.h"
#include "riskplan/scenario/scenario.h"

namespace riskplan {

// The random part of episode i: start, goal and hazard sources drawn from std::mt19937_64
// seeded by a hash of (config.seed, i), redrawn (deterministically, the whole draw at a time)
// until the rules hold (positions in their regions, start and goal collision-free with their
// clearance and at least min_distance apart, g at both ≤ max_endpoint_hazard when anything
// is drawn, a peak near the line when near_line is set); seed (sensor noise, BIT* sampler)
// is another hash of both.
struct EpisodeDraw {
  int episode = 0;
  std::uint64_t seed = 0;
  ScenarioPose start;
  ScenarioPose goal;
  std::vector<HazardSource> hazard_sources;
  // The base scenario's hazard.prior_sample with this episode's seed (absent without one).
  std::optional<PriorSampleHazard> prior_sample;
};

// The draws of the given episodes (the base world is built once for all). Throws
// ScenarioError when no draw in config.max_draws satisfies the rules of an episode.
std::vector<EpisodeDraw> drawEpisodes(const CampaignConfig& config,
                                      const std::vector<int>& episodes);

// The base scenario with a draw applied (named "<campaign>-<i>"), values checked.
Scenario episodeScenario(const CampaignConfig& config, const EpisodeDraw& draw);
// episodeScenario(config, drawEpisodes(config, {episode})[0]).
Scenario episodeScenario(const CampaignConfig& config, int episode);

// The episode scenario as variant v runs it (its planner and risk keys, values checked). For the
// oracle: the scenario the oracle's batch plan is made in (see runOracleEpisode).
Scenario variantScenario(const CampaignConfig& config, const Scenario& episode_scenario,
                         std::size_t variant);

// One (episode, variant) run: a row of episodes.csv.
struct CampaignEpisodeRow {
  int episode = 0;
  std::string variant;
  std::string planner;  // toString(VariantKind)
  std::uint64_t seed = 0;
  int num_sources = 0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double start_heading_rad = 0.0;
  double goal_heading_rad = 0.0;
  // success = goal_reached ∧ collision_free ∧ ¬exceeded_alpha ∧ error empty
  bool success = false;
  bool goal_reached = false;
  bool collision_free = false;
  bool exceeded_alpha = false;  // max_true_hazard > α
  double max_true_hazard = 0.0;
  double integrated_true_hazard = 0.0;  // ∫ g ds
  double length_above_alpha_m = 0.0;
  double path_length_m = 0.0;
  // path_length_m / the oracle's in this episode, when both reached the goal (NaN otherwise
  // or while the oracle's row is not yet there; filled when the results are collected).
  double path_length_ratio = std::numeric_limits<double>::quiet_NaN();
  double time_to_goal_s = -1.0;
  double min_clearance_m = 0.0;
  double final_goal_distance_m = 0.0;
  double max_tracking_error_m = 0.0;
  int steps = 0;
  int replans = 0;  // replans after the first plan
  int failed_replans = 0;
  int triggers = 0;
  std::size_t num_samples = 0;
  std::string error;  // why the episode could not run (empty when it ran)
  // How the mission ended: goal, time_limit, infeasible (no path under alpha by the belief),
  // step_limit; empty when it could not run.
  std::string verdict;
  std::string verdict_reason;  // why an infeasible mission ended (EpisodeMetrics::verdict_reason)
  // Wall clock (kCampaignTimingColumns): over the planning calls that computed a plan,
  // first plan included.
  double plan_time_median_ms = 0.0;
  double plan_time_p95_ms = 0.0;
  double plan_time_max_ms = 0.0;
  double first_plan_ms = 0.0;
  double wall_time_s = 0.0;  // the whole episode
};

// One step of one run: a row of steps.csv.
struct CampaignStepRow {
  int episode = 0;
  std::string variant;
  int step = 0;
  double t_s = 0.0;
  std::size_t num_samples = 0;
  bool replanned = false;
  bool triggered = false;
  bool plan_usable = true;
  std::string status;       // the supervisor's decision: accepted, repaired, stopped, ... (toString(StepStatus))
  std::string rejected_by;  // the plan-check test the proposal failed, empty when none
  double true_hazard = 0.0;
  double max_plan_risk = 0.0;
  double executed_plan_risk = 0.0;  // max r_β over the execution span of the plan followed
  double planning_time_ms = 0.0;  // wall clock
  std::string global_search;      // the hybrid planner's search trigger at this step, or empty
  double global_search_ms = 0.0;  // its wall-clock time (part of planning_time_ms)
};

// Columns of episodes.csv / steps.csv whose values are wall-clock times.
extern const std::vector<std::string> kCampaignTimingColumns;

// The CSV header and row text (values printed as the shortest decimal that reads back to
// the same double, so rows round-trip exactly).
std::string campaignEpisodeHeader();
std::string toCsv(const CampaignEpisodeRow& row);
std::string campaignStepHeader();
std::string toCsv(const CampaignStepRow& row);
// Parses rows written by toCsv; throws std::invalid_argument for a malformed line.
CampaignEpisodeRow parseEpisodeRow(const std::string& line);
CampaignStepRow parseStepRow(const std::string& line);

// Runs variant v on episode i, and returns its row and steps. Never throws for a failure of
// the episode itself: the row then carries the error.
struct CampaignRun {
  CampaignEpisodeRow row;
  std::vector<CampaignStepRow> steps;
};
CampaignRun runCampaignEpisode(const CampaignConfig& config, int episode, std::size_t variant);

}  // namespace riskplan
