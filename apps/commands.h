#pragma once
// The command-line tool's commands as library functions (apps/riskplan_main.cpp only parses
// arguments). Each returns the process exit status:
//   0  success (replay: goal reached, no collision, exposure within the scenario's bound)
//   1  the run completed but failed its mission (metrics and figures are still written)
//   2  bad input: scenario file, options, or an output directory that exists without --force
//   3  internal failure (plotting failed, unexpected exception)

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace riskplan {

struct ReplayCommandOptions {
  std::string scenario_path;
  std::string out_dir;
  bool force = false;               // clear riskplan's own outputs in an existing directory
  bool quiet = false;               // no progress lines
  bool plots = true;                // run the plotting script
  std::optional<bool> risk_enabled; // override the scenario's risk.enabled
  // Replay one episode of a campaign: scenario_path is then a campaign file, and the episode's
  // scenario is drawn and given the named variant's overrides exactly as the campaign runs it.
  std::optional<int> campaign_episode;
  std::string campaign_variant;     // required with campaign_episode
  std::string plot_script;          // apps/plot_run.py
  std::string python = "/usr/bin/python3";
  // Passed to plot_script after the run directory (--format pdf, --color-range LO HI).
  std::vector<std::string> plot_arguments;
};

int replayCommand(const ReplayCommandOptions& options, std::ostream& out, std::ostream& err);

// Writes episode `episode` of the campaign as variant `variant` to `out` as a scenario file
// (scenarioYaml) that `replay` runs to the same metrics as `replay CAMPAIGN --episode`.
int exportEpisodeCommand(const std::string& campaign_path, int episode,
                         const std::string& variant, std::ostream& out, std::ostream& err);

// Parses and checks the scenario, builds its world and checks start and goal; runs nothing.
// explain: also print what the file amounts to (scenarioExplanation).
int validateCommand(const std::string& scenario_path, std::ostream& out, std::ostream& err,
                    bool explain = false);

}  // namespace riskplan
