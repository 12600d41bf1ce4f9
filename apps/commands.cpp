#include "commands.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <new>
#include <set>
#include <stdexcept>
#include <vector>

#include "riskplan/scenario/scenario.h"
#include "riskplan/core/version.h"
#include "riskplan/eval/campaign.h"
#include "riskplan/sim/interrupt.h"
#include "riskplan/sim/run_output.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {

namespace fs = std::filesystem;

namespace {

// Top-level files every replay writes. A directory without a manifest (written by an older
// riskplan) gets these replaced under --force; nothing else in it is touched.
const char* const kOutputFiles[] = {"executed.csv", "samples.csv", "triggers.csv",
                                    "steps.csv",    "run.json",    "metrics.json",
                                    "timing.json",  "animation.gif"};
const char* const kOutputDirectories[] = {"fields", "plans", "figures"};

// Whether `name` in fields/, plans/ or figures/ is one a replay writes.
bool isRunFileName(const std::string& name) {
  auto numbered = [&](const std::string& prefix, const std::string& suffix) {
    if (name.size() != prefix.size() + 4 + suffix.size()) return false;
    if (name.compare(0, prefix.size(), prefix) != 0) return false;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
    for (std::size_t i = prefix.size(); i < prefix.size() + 4; ++i) {
      if (name[i] < '0' || name[i] > '9') return false;
    }
    return true;
  };
  for (const char* figure : {".png", ".pdf", ".svg"}) {  // plot_run.py --format
    for (const char* stem : {"initial", "final", "summary", "panels", "gp_fields"}) {
      if (name == std::string(stem) + figure) return true;
    }
    if (numbered("step_", figure)) return true;
  }
  return name == "grid.json" || name == "true_hazard.csv" || name == "sdf.csv" ||
         numbered("belief_step_", ".csv") || numbered("mean_step_", ".csv") ||
         numbered("sigma_step_", ".csv") || numbered("plan_step_", ".csv");
}

// Whether run.json was written by riskplan (its keys), read before --force removes it.
bool isLegacyRunJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return false;
  const nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
  return run.is_object() && run.contains("scenario") && run.contains("planner") &&
         run.contains("snapshot_steps");
}

// Returns an error message, or empty when out_dir may be written. --force removes what the
// previous run's manifest lists and nothing else: a user's own files, also those in figures/,
// plans/ or fields/, stay, and one that a run would overwrite is a refusal, not a deletion.
std::string prepareOutputDirectory(const std::string& out_dir, bool force) {
  std::error_code ec;
  const fs::path root(out_dir);
  if (fs::exists(root, ec)) {
    if (!fs::is_directory(root, ec)) return "'" + out_dir + "' exists and is not a directory";
    if (!fs::is_empty(root, ec)) {
      if (!force) {
        return "output directory '" + out_dir +
               "' already exists and is not empty; pass --force to overwrite riskplan's outputs "
               "in it";
      }
      const bool has_manifest = fs::exists(root / kManifestFile, ec);
      for (const std::string& relative : readManifest(out_dir)) {
        const fs::path path = root / relative;
        if (!fs::is_directory(fs::symlink_status(path, ec))) fs::remove(path, ec);
        fs::remove(path.string() + ".tmp", ec);
      }
      fs::remove(root / kManifestFile, ec);
      // A run directory of a riskplan from before the manifest: its run.json says so, and
      // the files in its folders that bear riskplan's names are taken to be riskplan's.
      const bool legacy_run = !has_manifest && isLegacyRunJson(root / "run.json");
      if (!has_manifest) {
        for (const char* file : kOutputFiles) {
          if (fs::is_regular_file(fs::symlink_status(root / file, ec))) fs::remove(root / file, ec);
        }
      }
      for (const char* directory : kOutputDirectories) {
        const fs::path sub = root / directory;
        if (!fs::is_directory(sub, ec)) continue;
        std::vector<fs::path> entries;
        for (const auto& entry : fs::directory_iterator(sub, ec)) entries.push_back(entry.path());
        for (const fs::path& entry : entries) {
          if (!isRunFileName(entry.filename().string())) continue;
          if (legacy_run && fs::is_regular_file(fs::symlink_status(entry, ec))) {
            fs::remove(entry, ec);
            continue;
          }
          return "'" + entry.string() +
                 "' is not listed in riskplan's manifest, and this run would overwrite it; "
                 "move it away or use another --out directory";
        }
        fs::remove(sub, ec);  // only succeeds when empty
      }
    }
  }
  fs::create_directories(root, ec);
  if (ec) return "cannot create output directory '" + out_dir + "': " + ec.message();
  // A probe now, so that an unwritable directory is bad input here rather than an internal
  // failure after the episode.
  const fs::path probe = root / ".riskplan_write_probe";
  {
    std::ofstream out(probe);
    out << "probe\n";
    out.flush();
    if (!out) return "cannot write in output directory '" + out_dir + "'";
  }
  fs::remove(probe, ec);
  return {};
}

// Entries of `directory` (relative to root), for telling the plotter's files from others.
std::set<std::string> entriesOf(const fs::path& root, const std::string& directory) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root / directory, ec)) {
    names.insert(directory + "/" + entry.path().filename().string());
  }
  return names;
}

// The world built to validate the start and goal is handed out through `world` (if given),
// so that the run does not build it again.
Scenario loadChecked(const std::string& path, std::ostream& err,
                     std::shared_ptr<const World>* world = nullptr) {
  Scenario scenario = loadScenario(path);
  auto built = std::make_shared<const World>(buildWorld(scenario));
  validateScenario(scenario, *built);
  if (world) *world = std::move(built);
  for (const std::string& warning : scenarioWarnings(scenario)) err << warning << "\n";
  return scenario;
}

// Episode `episode` of the campaign at `path` as variant `variant_name` runs it, its start and
// goal validated on its world. Throws std::invalid_argument for an episode or variant the
// campaign does not have.
Scenario campaignEpisodeScenario(const std::string& path, int episode,
                                 const std::string& variant_name,
                                 std::shared_ptr<const World>* world = nullptr) {
  const CampaignConfig config = loadCampaign(path);
  if (episode < 0 || episode >= config.episodes) {
    throw std::invalid_argument("--episode " + std::to_string(episode) + " is outside [0, " +
                                std::to_string(config.episodes - 1) + "] (" +
                                std::to_string(config.episodes) + " episodes in " + path + ")");
  }
  std::string names;
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const CampaignVariant& variant = config.variants[v];
    if (variant.name != variant_name) {
      names += (names.empty() ? "" : ", ") + variant.name;
      continue;
    }
    if (variant.kind == VariantKind::kOracle) {
      throw std::invalid_argument("--variant " + variant_name +
                                  ": the oracle is replayed only inside a campaign");
    }
    Scenario scenario = variantScenario(config, episodeScenario(config, episode), v);
    auto built = std::make_shared<const World>(buildWorld(scenario));
    validateScenario(scenario, *built);
    if (world) *world = std::move(built);
    return scenario;
  }
  throw std::invalid_argument("--variant '" + variant_name + "' is not a variant of " + path +
                              " (variants: " + names + ")");
}

// Status 2 for the input error being handled (call it from a catch block): a bad request
// (std::invalid_argument) as "riskplan COMMAND: …", a file error as the ScenarioError's own
// "file:line:col: key: …", anything else prefixed by the path.
int reportInputError(std::ostream& err, const std::string& command, const std::string& path) {
  try {
    throw;
  } catch (const std::invalid_argument& e) {
    err << "riskplan " << command << ": " << e.what() << "\n";
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
  } catch (const std::exception& e) {
    err << path << ": " << e.what() << "\n";
  }
  return 2;
}

}  // namespace

int exportEpisodeCommand(const std::string& campaign_path, int episode,
                         const std::string& variant, std::ostream& out, std::ostream& err) {
  try {
    const Scenario scenario = campaignEpisodeScenario(campaign_path, episode, variant);
    out << scenarioYaml(scenario, "Episode " + std::to_string(episode) + " of the campaign " +
                                      campaign_path + " as its variant '" + variant +
                                      "', exported by riskplan " + versionString() +
                                      ".\nReplaying this file reproduces `riskplan replay " +
                                      campaign_path + " --episode " + std::to_string(episode) +
                                      " --variant " + variant + "`.");
    return 0;
  } catch (...) {
    return reportInputError(err, "campaign", campaign_path);
  }
}

int validateCommand(const std::string& scenario_path, std::ostream& out, std::ostream& err,
                    bool explain) {
  try {
    const Scenario scenario = loadChecked(scenario_path, err);
    out << scenario_path << ": ok (" << scenario.name << ", "
        << toString(scenario.planner.type) << ", "
        << toString(scenario.robot.type) << " robot)\n";
    if (explain) {
      for (const std::string& line : scenarioExplanation(scenario)) out << "  " << line << "\n";
    }
    return 0;
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << scenario_path << ": " << e.what() << "\n";
    return 2;
  }
}

int replayCommand(const ReplayCommandOptions& options, std::ostream& out, std::ostream& err) {
  Scenario scenario;
  std::shared_ptr<const World> world;  // built once: validated on, then run on
  try {
    if (options.campaign_episode) {
      scenario = campaignEpisodeScenario(options.scenario_path, *options.campaign_episode,
                                         options.campaign_variant, &world);
    } else {
      scenario = loadChecked(options.scenario_path, err, &world);
    }
  } catch (...) {
    return reportInputError(err, "replay", options.scenario_path);
  }
  if (options.out_dir.empty()) {
    err << "riskplan replay: --out DIR is required\n";
    return 2;
  }
  if (const std::string problem = prepareOutputDirectory(options.out_dir, options.force);
      !problem.empty()) {
    err << "riskplan replay: " << problem << "\n";
    return 2;
  }

  setInterruptMessage("the run in " + options.out_dir +
                      " is incomplete (run.json status is not \"complete\")");
  ReplayOptions replay;
  replay.out_dir = options.out_dir;
  replay.figures_to_follow = options.plots;
  replay.overrides.risk_enabled = options.risk_enabled;
  replay.overrides.world = world;
  if (!options.quiet) replay.progress = [&out](const std::string& line) { out << line << "\n" << std::flush; };

  EpisodeResult result;
  const auto started = std::chrono::steady_clock::now();
  try {
    if (!options.quiet) {
      out << "replaying " << options.scenario_path;
      if (options.campaign_episode) {
        out << " episode " << *options.campaign_episode << " variant " << options.campaign_variant;
      }
      out << " -> " << options.out_dir << "\n";
    }
    result = replayScenario(scenario, replay);
  } catch (const std::bad_alloc&) {
    err << "riskplan replay: " << options.scenario_path
        << ": out of memory; the scenario needs more than this machine gives it (see the size "
           "limits in docs/scenarios.md)\n";
    return 3;
  } catch (const std::exception& e) {
    err << "riskplan replay: " << options.scenario_path << ": " << e.what() << "\n";
    return 3;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  bool animation_written = false;
  if (options.plots) {
    std::vector<std::string> command = {options.python, options.plot_script, options.out_dir};
    command.insert(command.end(), options.plot_arguments.begin(), options.plot_arguments.end());
    if (options.quiet) command.push_back("--quiet");
    if (!options.quiet) out << "drawing figures\n" << std::flush;
    const fs::path root(options.out_dir);
    const std::set<std::string> before = entriesOf(root, "figures");
    std::error_code ec;
    const bool had_animation = fs::exists(root / "animation.gif", ec);
    std::string error;
    const int status = runChildProcess(command, &error);
    // What the plotter added, so that a later --force removes it too.
    std::vector<std::string> drawn;
    for (const std::string& name : entriesOf(root, "figures")) {
      if (!before.count(name)) drawn.push_back(name);
    }
    animation_written = fs::exists(root / "animation.gif", ec);
    if (animation_written && !had_animation) drawn.push_back("animation.gif");
    appendToManifest(options.out_dir, drawn);
    if (status != 0) {
      err << "riskplan replay: plotting failed ("
          << (error.empty() ? "exit status " + std::to_string(status) : error) << ": "
          << options.python << " " << options.plot_script << " " << options.out_dir << ")\n";
      return 3;
    }
  }
  markRunComplete(options.out_dir);
  setInterruptMessage("");

  const EpisodeMetrics& m = result.metrics;
  const bool within_bound = m.max_true_hazard <= scenario.expect.max_hazard;
  const bool success = m.goal_reached && m.collision_free && within_bound;
  if (!options.quiet || !success) {
    std::ostream& stream = success ? out : err;
    stream << (success ? "done" : "MISSION FAILED") << " in " << seconds << " s: goal "
           << (m.goal_reached ? "reached" : "NOT reached") << ", "
           << (m.collision_free ? "no collision" : "COLLISION") << ", max true hazard "
           << m.max_true_hazard << " (bound " << scenario.expect.max_hazard << "), path "
           << m.path_length_m << " m, replanning median " << m.planning_time_median_ms << " ms\n";
    // Why the mission ended, when it was not the goal: the verdict is the run's answer.
    if (!m.goal_reached) {
      stream << "mission ended: " << m.verdict
             << (m.verdict_reason.empty() ? "" : " (" + m.verdict_reason + ")") << "\n";
    }
    stream << "outputs: " << options.out_dir << "/metrics.json";
    if (options.plots) stream << ", figures in " << options.out_dir << "/figures/";
    if (animation_written) stream << ", animation " << options.out_dir << "/animation.gif";
    stream << "\n";
  }
  return success ? 0 : 1;
}

}  // namespace riskplan
