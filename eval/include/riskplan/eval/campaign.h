#pragma once
// Evaluation campaigns (docs/campaigns.md): a family of randomised scenarios crossed with
// planner variants, every (episode, variant) pair run as one closed-loop episode, the results
// written as CSV rows and summarised per variant.
//
// Use:
//   CampaignConfig config = loadCampaign("data/campaigns/point_small.yaml");  // ScenarioError
//   CampaignRunReport report = runCampaign(config, {.out_dir = "out"});
//
// Reproducibility: episode i's scenario is a pure function of (seed, i) and the rules, every
// variant runs on that same scenario (a paired comparison), and each episode owns its GP,
// planner and sensor, so every column except the wall-clock timing columns
// (kCampaignTimingColumns) is identical for any thread count and order.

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

#include "riskplan/core/hazard_field.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/sim/episode.h"

namespace riskplan {

// ----------------------------------------------------------------------------------------
// Configuration

// A number drawn uniformly from [min, max]; min == max is a fixed value.
struct ValueRange {
  double min = 0.0;
  double max = 0.0;
};

// A point drawn uniformly from the box [min, max] (per component).
struct BoxRange {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

enum class HeadingRule {
  kBase,         // the base scenario's heading
  kRange,        // uniform in heading (a fixed value when min == max), rad
  kTowardsGoal,  // along the straight line start → goal (start and goal alike)
};

// `start:` / `goal:` — where the pose is drawn; absent: the base scenario's pose.
struct PoseRule {
  BoxRange position;
  HeadingRule heading_rule = HeadingRule::kBase;
  ValueRange heading;        // rad, with kRange
  double clearance_m = 0.0;  // every body sphere at least this far from obstacles
};

// `hazard:` — the sources of the true hazard field; absent: the base scenario's sources.
// Each source's parameters are drawn independently (HazardSource, docs/math.md#hazard-model).
struct HazardRule {
  int min_sources = 1;
  int max_sources = 1;
  BoxRange centre;                // (c₁, c₂), m; the peak sits at c + r (sin 2πτ, cos 2πτ)
  ValueRange gain{100.0, 100.0};  // k
  BoxRange width;                 // (w₁, w₂), m; default: HazardSource's 1.1 × 0.9
  ValueRange phase{0.0, 1.0};     // τ
  ValueRange orbit_radius{1.5, 1.5};  // r, m
  // g at the start and at the goal must not exceed this (hazard units); default α/2, so that
  // no episode is lost before the planner has a choice.
  std::optional<double> max_endpoint_hazard;
  // When set: some source's peak lies within this distance (m) of the straight start–goal
  // segment, so that the straight line is hazardous and risk matters.
  std::optional<double> near_line_m;
};

enum class VariantKind { kIgpmp2, kBitStar, kOracle };

// "igpmp2" | "bitstar" | "oracle".
std::string toString(VariantKind kind);

// One planner setting to compare: the base scenario's `planner:` and `risk:` with the
// variant's entries read over them by the scenario file's own section readers
// (scenario_sections.h), so the keys, names, defaults and checks are a scenario file's.
struct CampaignVariant {
  std::string name;  // [A-Za-z0-9_.-]+, unique in the campaign
  VariantKind kind = VariantKind::kIgpmp2;
  ScenarioPlanner planner;  // the planner keys every episode of this variant runs with
  ScenarioRisk risk;        // likewise the risk keys (α, α_plan and check stay the base's)
  // Scenario key path ("risk.beta") → where the override is written in the campaign file,
  // so value errors of the resulting scenario point at the campaign line.
  std::map<std::string, SourceLocation> locations;
  SourceLocation location;  // the variant's list entry
  std::string fingerprint;  // hash of its canonical YAML (resume check)
};

// The oracle's knowledge of the truth: a GP holding noise-free readings of g on a lattice
// around every source (see truthGp).
struct OracleSettings {
  double spacing = 0.75;      // lattice spacing, in units of the oracle's length scale ℓ_o
  double margin = 3.5;        // half-size of the sampled box around a peak, in source widths
  double noise_ratio = 1e-6;  // σ_n² / s_f² of the truth GP
  // The oracle plans against α·(1 − alpha_margin): its risk term is a soft penalty that is
  // zero up to the threshold, so planned against α itself its path runs along g = α and
  // overshoots it by ~0.01 % of α, which would count as exceeding α.
  double alpha_margin = 0.05;
  // Cell size of the grid search on the truth that gives the optimiser its initial path, m.
  double grid_resolution_m = 0.1;
};

struct CampaignConfig {
  std::string name;  // default: the file name without extension
  std::string description;
  std::string file;                // as passed to loadCampaign
  std::string base_scenario_path;  // resolved against the campaign file's directory
  Scenario base;                   // loaded and checked
  int episodes = 1;
  std::uint64_t seed = 0;
  int max_draws = 1000;  // attempts per episode before the rules are declared unsatisfiable
  std::optional<PoseRule> start;
  std::optional<PoseRule> goal;
  double min_distance_m = 0.0;  // between the drawn start and goal
  std::optional<HazardRule> hazard;
  OracleSettings oracle;
  std::vector<CampaignVariant> variants;
  // Hash of everything that determines the episodes (rules, seed, base scenario, riskplan
  // version) but not the episode count or the variants.
  std::string family_fingerprint;
  std::map<std::string, SourceLocation> locations;  // key path → where it was written

  SourceLocation locate(const std::string& key_path) const;
  // Index of the oracle variant, −1 when the campaign has none.
  int oracleIndex() const;
};

// Parses and checks a campaign file and its base scenario: unknown keys, wrong types,
// empty ranges, regions outside the world, a BIT* variant on a car or without
// planner.bitstar.max_iterations (a time budget alone is not reproducible), more than one
// oracle, and every variant's scenario passes checkScenarioValues. Throws ScenarioError
// ("file:line:col: key.path: message").
CampaignConfig loadCampaign(const std::string& path);

// ----------------------------------------------------------------------------------------
// Episodes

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

// The truth GP: noise-free readings g(p) on a square lattice of spacing spacing·ℓ_o over the
// world bounds, kept where p is within margin·w of some source's peak (per axis), with
// ℓ_o = min over sources of min(w₁, w₂)/√2 — a source with w₁ = w₂ = w is then exactly
// k·κ(p, peak) — s_f² = (max gain)² and σ_n² = noise_ratio·s_f². Far from every source the
// GP's zero prior mean is the truth (g < 1e-5·k there). An empty field gives an empty GP.
std::shared_ptr<GaussianProcess> truthGp(const HazardField& hazard, const WorldBounds& bounds,
                                         const OracleSettings& settings);

// The oracle: a plan made once, at the start, knowing the true g, and followed without
// replanning. It is the iGPMP2 batch optimisation (the scenario's planner.igpmp2 settings)
// whose risk cost is the expectation on truthGp (r = μ ≈ g: the truth has no uncertainty to
// hedge) with threshold α′ = α·(1 − alpha_margin) and the scenario's γ and σ_risk, started
// from two initial paths: the A* path on a grid_resolution_m grid minimising
// length·(1 + 1000·max(0, g − α′)/α′) among cells whose bounding disc keeps obstacle_epsilon
// of clearance (string-pulled), and the straight line (optimised without risk first, as the
// risk term alone can drag it through an obstacle). Of the two plans it keeps the
// collision-free one that keeps the true g ≤ α and is shorter (else the less exposed). The
// episode runs through the same loop and metrics (against α) as every planner.
EpisodeResult runOracleEpisode(const Scenario& scenario, const OracleSettings& settings);

// ----------------------------------------------------------------------------------------
// Results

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

// The 95 % Wilson score interval of a rate of k in n (docs/campaigns.md#summary-per-variant):
// unlike the normal approximation it stays inside [0, 1] and does not shrink to a point at
// k = 0 or k = n (0 of 20 gives [0, 0.161]). NaN bounds for n = 0.
struct RateInterval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};
RateInterval wilsonInterval(int k, int n);

struct VariantSummary {
  std::string variant;
  std::string planner;
  std::string setting;  // e.g. "CVaR β=0.2, exact gradient"
  int episodes = 0;
  int errors = 0;
  double success_rate = 0.0;
  double goal_rate = 0.0;
  double infeasible_rate = 0.0;  // missions ended by the infeasible verdict, of all episodes
  double time_limit_rate = 0.0;  // missions ended by the mission time limit, of all episodes
  double collision_rate = 0.0;
  double exceed_alpha_rate = 0.0;
  RateInterval success_interval, collision_interval, exceed_alpha_interval;  // 95 % Wilson
  double max_hazard_mean = 0.0;
  double max_hazard_p95 = 0.0;
  double integrated_hazard_mean = 0.0;
  int ratio_episodes = 0;  // episodes with a path-length ratio
  double length_ratio_mean = std::numeric_limits<double>::quiet_NaN();
  double length_ratio_median = std::numeric_limits<double>::quiet_NaN();
  double replans_mean = 0.0;
  // Pooled over every planning call of the variant's steps (replanned steps, step 0 included).
  double plan_time_median_ms = 0.0;
  double plan_time_p95_ms = 0.0;
};

// Fills path_length_ratio in rows (against the oracle's row of the same episode) and
// summarises them per variant, in the config's variant order; rows with an episode index
// ≥ config.episodes or an unknown variant are left out.
std::vector<VariantSummary> summarizeCampaign(const CampaignConfig& config,
                                              std::vector<CampaignEpisodeRow>& rows,
                                              const std::vector<CampaignStepRow>& steps);

std::string summaryMarkdown(const CampaignConfig& config,
                            const std::vector<VariantSummary>& summary);

// Paired comparison of every two variants over the episodes both ran (summary.md): in how
// many one succeeded and the other did not (and the exact two-sided McNemar p of that split),
// and the same for max g > α. Rows as summarizeCampaign leaves them.
std::string pairedMarkdown(const CampaignConfig& config,
                           const std::vector<CampaignEpisodeRow>& rows);

// Exact two-sided McNemar (sign) test of b discordant pairs one way against c the other:
// min(1, 2 P(X ≤ min(b, c))), X ~ Binomial(b + c, 1/2); 1 when b + c = 0.
double mcnemarExactP(int b, int c);
std::string summaryCsv(const std::vector<VariantSummary>& summary);

// ----------------------------------------------------------------------------------------
// Running

// The output directory does not fit the campaign (a previous run of a different campaign),
// or cannot be used.
class CampaignDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CampaignProgress {
  int done = 0;     // runs finished, skipped ones included
  int total = 0;    // episodes × variants
  int skipped = 0;  // finished in an earlier run of the same campaign
  double elapsed_s = 0.0;
  double eta_s = -1.0;  // −1 until a run has finished in this session
  int episode = -1;     // the run that just finished (−1 for the initial report)
  std::string variant;
};

struct CampaignRunOptions {
  std::string out_dir;
  int threads = 0;     // 0: std::thread::hardware_concurrency()
  bool force = false;  // clear earlier results in out_dir instead of resuming them
  // The command that reproduces the run, for summary.md ("" writes `riskplan campaign FILE
  // --out DIR`); the CLI passes the one it ran, --episodes and --threads included.
  std::string command;
  // Hold an flock on out_dir/campaign.lock while running (the CLI takes it itself, to cover
  // the plotting as well).
  bool lock = true;
  // Called once before the first run and after every run, from the worker that finished it
  // (calls are serialised).
  std::function<void(const CampaignProgress&)> progress;
};

struct CampaignRunReport {
  int total = 0;
  int skipped = 0;  // resumed: not run again
  int run = 0;      // run in this call
  int errors = 0;   // rows (all, not only this call's) whose episode could not run
  int threads = 0;            // worker threads used: the request, capped at the pending runs
  int threads_requested = 0;  // what was asked (0 resolved to the core count)
  double wall_time_s = 0.0;
  std::vector<CampaignEpisodeRow> rows;  // every finished row, sorted by (episode, variant)
  std::vector<VariantSummary> summary;
};

// Runs every (episode, variant) pair not yet in out_dir, on a pool of threads, appending
// each finished run to out_dir/episodes.csv and out_dir/steps.csv (flushed per run, so an
// interrupted campaign resumes where it stopped), then rewrites both files sorted, with the
// path-length ratios, and writes summary.md, summary.csv and campaign.json.
// BIT* runs are serialised (at most one at a time, alongside iGPMP2 runs): OMPL's log level is
// a process-wide variable every BitStarPlanner writes without synchronisation.
// Throws CampaignDirectoryError when out_dir holds results of a different campaign (unless
// options.force) or cannot be written; ScenarioError when an episode's rules cannot be met.
CampaignRunReport runCampaign(const CampaignConfig& config, const CampaignRunOptions& options);

// ----------------------------------------------------------------------------------------
// Command line

struct CampaignCommandOptions {
  std::string config_path;
  std::string out_dir;
  int threads = 0;
  std::optional<int> episodes;  // override the file's episode count
  bool force = false;
  bool quiet = false;
  bool plots = true;
  bool tty = false;         // stderr is a terminal: one updating progress line instead of lines
  std::string plot_script;  // apps/plot_campaign.py
  std::string python = "/usr/bin/python3";
};

// `riskplan campaign CONFIG --out DIR`. Exit status: 0 done (runs whose episode could not
// run are reported, and counted as failures in the summary), 2 bad input (campaign or base
// scenario file, options, a directory with another campaign's results without --force),
// 3 internal failure (plotting failed, I/O error, unexpected exception).
int campaignCommand(const CampaignCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace riskplan
