// riskplan: replay and validate scenario files, run evaluation campaigns. Parses arguments;
// the work is in commands.h (the subcommands) and the library (riskplan/eval/campaign.h).

#include <unistd.h>

#include <glog/logging.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "riskplan/core/format.h"
#include "riskplan/core/version.h"
#include "riskplan/eval/campaign.h"
#include "commands.h"
#include "riskplan/sim/interrupt.h"

namespace {

// An installed CLI (<prefix>/bin/riskplan) uses the installed <prefix>/share/riskplan/
// plot_run.py, found relative to its own path so that the prefix can be moved; a build-tree
// binary has none there and uses the source tree's apps/plot_run.py.
std::string defaultPlotScript() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / RISKPLAN_SHARE_FROM_BINDIR / "plot_run.py";
    if (fs::is_regular_file(installed, ec)) return installed.lexically_normal().string();
  }
  return RISKPLAN_PLOT_SCRIPT;
}

// One line for a mistyped subcommand or long option, with the nearest valid name, or "" when
// every word is known. Checked before CLI11 parses, whose own message for "repaly" is "A
// subcommand is required" and for "--otu" names the required option it then misses.
std::string unknownWord(int argc, char** argv, const std::vector<CLI::App*>& subcommands) {
  if (argc < 2 || argv[1][0] == '-') return "";
  std::vector<std::string> names;
  const CLI::App* chosen = nullptr;
  for (const CLI::App* sub : subcommands) {
    names.push_back(sub->get_name());
    if (sub->get_name() == argv[1]) chosen = sub;
  }
  auto hint = [](const std::string& closest, const std::string& prefix) {
    return closest.empty() ? std::string() : " (did you mean '" + prefix + closest + "'?)";
  };
  if (chosen == nullptr) {
    return std::string("unknown subcommand '") + argv[1] + "'" +
           hint(riskplan::closestName(argv[1], names), "") +
           "; subcommands: " + riskplan::joinNames(names);
  }
  int first = 2;
  std::string label = chosen->get_name();
  if (argc > 2) {  // a subcommand's own subcommand (campaign merge)
    for (const CLI::App* sub : chosen->get_subcommands({})) {
      if (sub->get_name() == argv[2]) {
        chosen = sub;
        first = 3;
        label += " " + sub->get_name();
      }
    }
  }
  std::vector<std::string> options{"help"};
  for (const CLI::Option* option : chosen->get_options()) {
    for (const std::string& name : option->get_lnames()) options.push_back(name);
  }
  for (int i = first; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (word.rfind("--", 0) != 0) continue;
    const std::string name = word.substr(2, word.find('=') - 2);
    if (std::find(options.begin(), options.end(), name) == options.end()) {
      return label + ": unknown option '--" + name + "'" +
             hint(riskplan::closestName(name, options), "--") + "; run 'riskplan " +
             label + " --help' for its options";
    }
  }
  return "";
}

// --figure-format: png, pdf or svg, several comma-separated (plot_run.py / plot_campaign.py
// --format).
const CLI::Validator kFigureFormats(
    [](std::string& value) {
      std::string::size_type begin = 0;
      while (true) {
        const std::string::size_type end = value.find(',', begin);
        const std::string item = value.substr(begin, end - begin);
        if (item != "png" && item != "pdf" && item != "svg") {
          return "'" + item + "' is not a figure format (png, pdf, svg; several comma-separated)";
        }
        if (end == std::string::npos) return std::string();
        begin = end + 1;
      }
    },
    "png|pdf|svg[,...]");

// --color-range LO,HI (or LO HI) as plot_run.py arguments; "" when LO < HI, else the message.
std::string colourRangeArguments(const std::vector<double>& range, std::vector<std::string>* out) {
  if (range.empty()) return "";
  if (range.size() != 2 || !(range[0] < range[1])) {
    return "--color-range: LO (" + riskplan::formatSignificant(range.front(), 9) +
           ") must be less than HI (" + riskplan::formatSignificant(range.back(), 9) + ")";
  }
  *out = {"--color-range", riskplan::formatSignificant(range[0], 17),
          riskplan::formatSignificant(range[1], 17)};
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  riskplan::installInterruptHandlers();
  // Ceres reports a failed solve through glog on stderr; riskplan already reports each one in
  // its own words (the step's "kept last plan" note), so only fatal glog messages remain.
  // InitGoogleLogging is not called: it would write log files into /tmp.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"riskplan: risk-aware motion planning in partially known environments"};
  app.set_version_flag("--version", riskplan::versionString());
  app.require_subcommand(1);

  riskplan::ReplayCommandOptions replay;
  const char* script = std::getenv("RISKPLAN_PLOT_SCRIPT");
  replay.plot_script = script ? script : defaultPlotScript();
  bool no_plots = false;
  bool risk_off = false;
  CLI::App* replay_cmd = app.add_subcommand("replay", "run a scenario's episode and write its outputs");
  replay_cmd->add_option("scenario", replay.scenario_path, "scenario YAML file")->required();
  replay_cmd->add_option("--out", replay.out_dir, "output directory")->required();
  replay_cmd->add_flag("--force", replay.force, "overwrite riskplan's outputs in an existing directory");
  replay_cmd->add_flag("--quiet", replay.quiet, "no progress output");
  replay_cmd->add_flag("--no-plots", no_plots, "write data only, no figures");
  replay_cmd->add_flag("--no-risk", risk_off, "plan risk-unaware (ignore risk.enabled)");
  int replay_episode = 0;
  CLI::Option* episode_option = replay_cmd->add_option(
      "--episode", replay_episode, "the file is a campaign: replay this episode of it (0-based)");
  replay_cmd->add_option("--variant", replay.campaign_variant,
                         "with --episode: the campaign variant to replay it with")
      ->needs(episode_option);
  episode_option->needs(replay_cmd->get_option("--variant"));
  std::string replay_formats;
  std::vector<double> replay_colour_range;
  replay_cmd->add_option("--figure-format", replay_formats,
                         "figure file format(s): png, pdf, svg, comma-separated (default png)")
      ->check(kFigureFormats);
  replay_cmd->add_option("--color-range", replay_colour_range,
                         "LO,HI: one colour scale for every map, in hazard units (default: the "
                         "run's own range)")
      ->delimiter(',')
      ->expected(2);

  std::string validate_path;
  CLI::App* validate_cmd = app.add_subcommand("validate", "check a scenario file without running it");
  validate_cmd->add_option("scenario", validate_path, "scenario YAML file")->required();
  bool explain = false;
  validate_cmd->add_flag("--explain", explain,
                         "also print where each hazard peak is, the prior risk of unexplored "
                         "space against alpha, and the grid and run sizes");

  riskplan::CampaignCommandOptions campaign;
  const char* campaign_script = std::getenv("RISKPLAN_CAMPAIGN_PLOT_SCRIPT");
  campaign.plot_script =
      campaign_script ? campaign_script
                      : (std::filesystem::path(defaultPlotScript()).parent_path() /
                         "plot_campaign.py").string();
  bool campaign_no_plots = false;
  int campaign_episodes = 0;
  CLI::App* campaign_cmd = app.add_subcommand(
      "campaign", "run a campaign file's randomised episodes for every planner variant");
  // Not ->required(): `campaign merge DIR...` has none (checked below).
  campaign_cmd->add_option("config", campaign.config_path, "campaign YAML file");
  campaign_cmd->add_option("--out", campaign.out_dir, "output directory (resumed if it holds "
                                                      "an earlier run of the same campaign)");
  int export_episode = 0;
  std::string export_variant;
  CLI::Option* export_option = campaign_cmd->add_option(
      "--export", export_episode,
      "write this episode (0-based) as a scenario file to stdout, and run nothing");
  campaign_cmd->add_option("--variant", export_variant, "with --export: the variant it runs as")
      ->needs(export_option);
  export_option->needs(campaign_cmd->get_option("--variant"));
  export_option->excludes(campaign_cmd->get_option("--out"));
  campaign_cmd->add_option("--threads", campaign.threads, "worker threads (0: one per core)");
  campaign_cmd->add_option("--episodes", campaign_episodes, "run this many episodes instead of "
                                                            "the file's count");
  campaign_cmd->add_flag("--force", campaign.force, "discard earlier results in the directory");
  campaign_cmd->add_flag("--quiet", campaign.quiet, "no progress or summary output");
  campaign_cmd->add_flag("--no-plots", campaign_no_plots, "write data and summaries, no figures");
  std::string campaign_formats;
  campaign_cmd->add_option("--figure-format", campaign_formats,
                           "figure file format(s): png, pdf, svg, comma-separated (default png)")
      ->check(kFigureFormats);
  std::string campaign_shard;
  campaign_cmd->add_option("--shard", campaign_shard,
                           "K/N: run only the episodes i with i mod N = K (K from 0, as "
                           "SLURM_ARRAY_TASK_ID); combine the shards with 'campaign merge'");

  riskplan::CampaignMergeCommandOptions merge;
  merge.plot_script = campaign.plot_script;
  bool merge_no_plots = false;
  CLI::App* merge_cmd = campaign_cmd->add_subcommand(
      "merge", "combine shard directories of one campaign into the directory one run writes");
  merge_cmd->add_option("shards", merge.inputs, "shard directories (--shard K/N runs)")
      ->required();
  merge_cmd->add_option("--out", merge.out_dir, "output directory (empty or new)")->required();
  merge_cmd->add_option("--config", merge.config_path,
                        "the campaign file (default: the one the shards recorded)");
  merge_cmd->add_flag("--force", merge.force, "replace riskplan's files in a non-empty --out");
  merge_cmd->add_flag("--quiet", merge.quiet, "no summary output");
  merge_cmd->add_flag("--no-plots", merge_no_plots, "write data and summaries, no figures");
  std::string merge_formats;
  merge_cmd->add_option("--figure-format", merge_formats,
                        "figure file format(s): png, pdf, svg, comma-separated (default png)")
      ->check(kFigureFormats);

  const std::string unknown = unknownWord(argc, argv, {replay_cmd, validate_cmd, campaign_cmd});
  if (!unknown.empty()) {
    std::cerr << "riskplan: " << unknown << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  if (*replay_cmd) {
    replay.plots = !no_plots;
    if (!replay_formats.empty()) replay.plot_arguments = {"--format", replay_formats};
    std::vector<std::string> range_arguments;
    if (const std::string problem = colourRangeArguments(replay_colour_range, &range_arguments);
        !problem.empty()) {
      std::cerr << "riskplan replay: " << problem << "\n";
      return 2;
    }
    replay.plot_arguments.insert(replay.plot_arguments.end(), range_arguments.begin(),
                                 range_arguments.end());
    if (risk_off) replay.risk_enabled = false;
    if (replay_cmd->count("--episode")) replay.campaign_episode = replay_episode;
    return riskplan::replayCommand(replay, std::cout, std::cerr);
  }
  if (*merge_cmd) {
    merge.plots = !merge_no_plots;
    if (!merge_formats.empty()) merge.plot_arguments = {"--format", merge_formats};
    return riskplan::campaignMergeCommand(merge, std::cout, std::cerr);
  }
  if (*campaign_cmd) {
    if (campaign.config_path.empty()) {
      std::cerr << "config is required\nRun with --help for more information.\n";
      return 2;
    }
    if (campaign_cmd->count("--export")) {
      return riskplan::exportEpisodeCommand(campaign.config_path, export_episode, export_variant,
                                            std::cout, std::cerr);
    }
    if (campaign.out_dir.empty()) {
      std::cerr << "--out is required\nRun with --help for more information.\n";
      return 2;
    }
    campaign.plots = !campaign_no_plots;
    if (!campaign_formats.empty()) campaign.plot_arguments = {"--format", campaign_formats};
    if (campaign_cmd->count("--episodes")) campaign.episodes = campaign_episodes;
    if (campaign_cmd->count("--shard")) campaign.shard = campaign_shard;
    campaign.tty = isatty(STDERR_FILENO) != 0;
    return riskplan::campaignCommand(campaign, std::cout, std::cerr);
  }
  return riskplan::validateCommand(validate_path, std::cout, std::cerr, explain);
}
