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

// This header is the runner; it includes the module's other headers: campaign_config.h (the
// file), campaign_episode.h (draws, scenarios, rows), campaign_oracle.h, campaign_results.h.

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
#include "riskplan/eval/campaign_episode.h"
#include "riskplan/eval/campaign_oracle.h"
#include "riskplan/eval/campaign_results.h"

namespace riskplan {

// The output directory does not fit the campaign (a previous run of a different campaign),
// or cannot be used.
class CampaignDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Shard K of N (docs/campaigns.md#on-a-cluster): the episodes i with i mod N = K, K counted
// from 0 (as SLURM_ARRAY_TASK_ID). Episode i depends on (seed, i) only, so N shards run
// anywhere and merged (mergeCampaignShards) give a whole run's rows. {0, 1}: the whole run.
struct CampaignShard {
  int index = 0;  // K, in [0, count)
  int count = 1;  // N ≥ 1
  bool whole() const { return count == 1; }
  bool holds(int episode) const { return episode % count == index; }
  std::string str() const;  // "K/N"
};
bool operator==(const CampaignShard& a, const CampaignShard& b);

// Parses "K/N" (decimal, 0 ≤ K < N ≤ 10⁶); throws std::invalid_argument naming the text and
// what is wrong with it.
CampaignShard parseCampaignShard(const std::string& text);

struct CampaignProgress {
  int done = 0;     // runs finished, skipped ones included
  int total = 0;    // episodes × variants (of the shard)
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
  // Run only this shard's episodes; campaign.json records it, and a directory holding another
  // shard (or a whole run) of the campaign is refused.
  CampaignShard shard;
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
  int total = 0;  // runs of the shard (the whole campaign: episodes × variants)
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
// Shards

struct CampaignMergeOptions {
  std::vector<std::string> inputs;  // shard (or whole-run) directories
  std::string out_dir;              // must be empty or absent, unless force
  bool force = false;               // replace riskplan's own files in a non-empty out_dir
  // The campaign file; "" uses the one the shards recorded (campaign.json "config", relative
  // to the current directory as when they ran). Either way it must still define the
  // campaign the shards ran (same fingerprints).
  std::string config_path;
  std::string command;  // for summary.md ("" writes `riskplan campaign merge ...`)
};

struct CampaignMergeReport {
  CampaignConfig config;  // as the shards ran it (their episode count)
  std::vector<CampaignShard> shards;  // of inputs, in order
  int total = 0;                      // episodes × variants
  int errors = 0;                     // rows whose episode could not run
  std::vector<CampaignEpisodeRow> rows;  // sorted by (episode, variant), ratios filled
  std::vector<VariantSummary> summary;
};

// Combines finished shards of one campaign into out_dir exactly as a single runCampaign of
// the whole campaign writes it: episodes.csv and steps.csv identical in every column but the
// wall-clock ones, campaign.json, campaign.yaml, summary.md, summary.csv (no figures).
// Throws CampaignDirectoryError, naming the directory and what is wrong, when an input is not
// a campaign directory or is still running, the inputs differ in campaign (episode family,
// variants, episode count), a shard is unfinished, the inputs leave episodes out or hold
// some twice (listed), or out_dir is not empty without force or is one of the inputs;
// ScenarioError when the campaign file does not load.
CampaignMergeReport mergeCampaignShards(const CampaignMergeOptions& options);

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
  // "K/N": run only that shard (parseCampaignShard; "" is an error); none: the whole run.
  std::optional<std::string> shard;
  bool tty = false;         // stderr is a terminal: one updating progress line instead of lines
  std::string plot_script;  // apps/plot_campaign.py
  std::string python = "/usr/bin/python3";
  std::vector<std::string> plot_arguments;  // passed to plot_script after DIR (--format svg)
};

// `riskplan campaign CONFIG --out DIR`. Exit status: 0 done (runs whose episode could not
// run are reported, and counted as failures in the summary), 2 bad input (campaign or base
// scenario file, options, a directory with another campaign's results without --force),
// 3 internal failure (plotting failed, I/O error, unexpected exception).
int campaignCommand(const CampaignCommandOptions& options, std::ostream& out, std::ostream& err);

struct CampaignMergeCommandOptions {
  std::vector<std::string> inputs;
  std::string out_dir;
  std::string config_path;  // --config; "" the one the shards recorded
  bool force = false;
  bool quiet = false;
  bool plots = true;
  std::string plot_script;  // apps/plot_campaign.py
  std::string python = "/usr/bin/python3";
  std::vector<std::string> plot_arguments;  // passed to plot_script after OUT (--format svg)
};

// `riskplan campaign merge DIR... --out OUT`: mergeCampaignShards, then the figures. Exit
// status: 0 done, 2 bad input (an input that is not a finished shard of the same campaign,
// missing or duplicated episodes, a non-empty OUT without --force), 3 internal failure.
int campaignMergeCommand(const CampaignMergeCommandOptions& options, std::ostream& out,
                         std::ostream& err);

}  // namespace riskplan
