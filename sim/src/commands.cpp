#include "riskplan/sim/commands.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "riskplan/core/scenario.h"
#include "riskplan/sim/run_output.h"
#include "riskplan/sim/scenario_runner.h"

namespace riskplan {

namespace fs = std::filesystem;

namespace {

// Everything a replay writes; --force removes exactly these, never anything else the user
// keeps in the directory.
const char* const kOutputEntries[] = {"fields",      "plans",       "figures",      "executed.csv",
                                      "samples.csv", "triggers.csv", "steps.csv",   "run.json",
                                      "metrics.json", "timing.json", "animation.gif"};

// Returns an error message, or empty when out_dir may be written.
std::string prepareOutputDirectory(const std::string& out_dir, bool force) {
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return {};
  if (!fs::is_directory(out_dir, ec)) return "'" + out_dir + "' exists and is not a directory";
  if (fs::is_empty(out_dir, ec)) return {};
  if (!force) {
    return "output directory '" + out_dir +
           "' already exists and is not empty; pass --force to overwrite riskplan's outputs in it";
  }
  for (const char* entry : kOutputEntries) fs::remove_all(fs::path(out_dir) / entry, ec);
  return {};
}

std::string shellQuote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

Scenario loadChecked(const std::string& path, std::ostream& err) {
  Scenario scenario = loadScenario(path);
  validateScenario(scenario, buildWorld(scenario));
  for (const std::string& warning : scenarioWarnings(scenario)) err << warning << "\n";
  return scenario;
}

}  // namespace

int validateCommand(const std::string& scenario_path, std::ostream& out, std::ostream& err) {
  try {
    const Scenario scenario = loadChecked(scenario_path, err);
    out << scenario_path << ": ok (" << scenario.name << ", "
        << (scenario.planner.type == PlannerKind::kIgpmp2 ? "igpmp2" : "bitstar") << ", "
        << toString(scenario.robot.type) << " robot)\n";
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
  try {
    scenario = loadChecked(options.scenario_path, err);
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << options.scenario_path << ": " << e.what() << "\n";
    return 2;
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

  ReplayOptions replay;
  replay.out_dir = options.out_dir;
  replay.overrides.risk_enabled = options.risk_enabled;
  if (!options.quiet) replay.progress = [&out](const std::string& line) { out << line << "\n" << std::flush; };

  EpisodeResult result;
  const auto started = std::chrono::steady_clock::now();
  try {
    if (!options.quiet) out << "replaying " << options.scenario_path << " -> " << options.out_dir << "\n";
    result = replayScenario(scenario, replay);
  } catch (const std::exception& e) {
    err << "riskplan replay: " << options.scenario_path << ": " << e.what() << "\n";
    return 3;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  if (options.plots) {
    std::string command = shellQuote(options.python) + " " + shellQuote(options.plot_script) + " " +
                          shellQuote(options.out_dir);
    if (options.quiet) command += " --quiet";
    if (!options.quiet) out << "drawing figures\n" << std::flush;
    if (std::system(command.c_str()) != 0) {
      err << "riskplan replay: plotting failed (" << command << ")\n";
      return 3;
    }
  }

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
    stream << "outputs: " << options.out_dir << "/metrics.json";
    if (options.plots) stream << ", figures in " << options.out_dir << "/figures/, animation "
                              << options.out_dir << "/animation.gif";
    stream << "\n";
  }
  return success ? 0 : 1;
}

}  // namespace riskplan
