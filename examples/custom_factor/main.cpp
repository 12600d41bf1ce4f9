// custom_factor: a user-defined cost term in riskplan, from outside riskplan.
//
// Replays a shipped scenario twice with the installed library, without and with a "keep clear
// of this point" term (keep_clear_term.h) added to every iGPMP2 window, prints a figure of
// merit (the executed path's minimum distance to the point, path length, hazard, mission) and
// draws the two executed paths over each other.
//
// Usage: custom_factor [SCENARIO] [--out DIR] [--point X Y] [--radius R] [--sigma S]
//                      [--no-plots] [--python PATH]
//   SCENARIO  an iGPMP2 scenario file (default: the installed source_on_line.yaml)
//   --out     output directory (default custom_factor_out); DIR/baseline and DIR/keep_clear
//             are riskplan run directories (replaced on every run), DIR/comparison.png the
//             overlay
//   --point   the point to keep clear of, m (default 3 3, on source_on_line's planned path)
//   --radius  R, m (default 1); --sigma σ of the hinge, m (default 0.05)
// Exit status: 0 the term moved the path (minimum distance up by more than R/10) to at least
// 0.9 R from the point and that run reached the goal without collision; 1 the term had no
// effect or that run failed; 2 bad arguments or scenario; 3 plotting failed.

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "keep_clear_term.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/scenario_runner.h"

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string scenario = std::string(RISKPLAN_DATA_DIR) + "/scenarios/source_on_line.yaml";
  std::string out_dir = "custom_factor_out";
  Eigen::Vector2d point{3.0, 3.0};
  double radius_m = 1.0;
  double sigma_m = 0.05;
  bool plots = true;
  std::string python = "/usr/bin/python3";
};

struct Run {
  riskplan::EpisodeResult result;
  double min_distance_m = std::numeric_limits<double>::infinity();
};

bool parse(int argc, char** argv, Options& o) {
  auto number = [&](int& i, double& value) {
    if (i + 1 >= argc) return false;
    char* end = nullptr;
    value = std::strtod(argv[++i], &end);
    return end != nullptr && *end == '\0';
  };
  bool have_scenario = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      o.out_dir = argv[++i];
    } else if (arg == "--point") {
      if (!number(i, o.point.x()) || !number(i, o.point.y())) return false;
    } else if (arg == "--radius") {
      if (!number(i, o.radius_m)) return false;
    } else if (arg == "--sigma") {
      if (!number(i, o.sigma_m)) return false;
    } else if (arg == "--no-plots") {
      o.plots = false;
    } else if (arg == "--python" && i + 1 < argc) {
      o.python = argv[++i];
    } else if (!arg.empty() && arg[0] != '-' && !have_scenario) {
      o.scenario = arg;
      have_scenario = true;
    } else {
      return false;
    }
  }
  return true;
}

// One replay into a fresh run directory, and the executed path's closest approach.
Run replay(const riskplan::Scenario& scenario, const riskplan::ScenarioOverrides& overrides,
           const fs::path& dir, const Eigen::Vector2d& point) {
  fs::remove_all(dir);
  riskplan::ReplayOptions options;
  options.out_dir = dir.string();
  options.overrides = overrides;
  Run run;
  run.result = riskplan::replayScenario(scenario, options);
  for (const riskplan::RobotState& s : run.result.executed) {
    run.min_distance_m = std::min(run.min_distance_m, (s.q.head<2>() - point).norm());
  }
  return run;
}

std::string shellQuote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

void printRow(const char* label, const Run& run) {
  const riskplan::EpisodeMetrics& m = run.result.metrics;
  std::cout << std::left << std::setw(22) << label << std::right << std::fixed
            << std::setprecision(3) << std::setw(14) << run.min_distance_m << std::setw(12)
            << m.path_length_m << std::setw(12) << m.max_true_hazard << std::setw(8)
            << (m.goal_reached ? "yes" : "NO") << std::setw(14) << (m.collision_free ? "yes" : "NO")
            << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse(argc, argv, options) || !(options.radius_m > 0.0) || !(options.sigma_m > 0.0)) {
    std::cerr << "usage: custom_factor [SCENARIO] [--out DIR] [--point X Y] [--radius R] "
                 "[--sigma S] [--no-plots] [--python PATH]\n";
    return 2;
  }

  riskplan::Scenario scenario;
  try {
    scenario = riskplan::loadScenario(options.scenario);
    riskplan::validateScenario(scenario, riskplan::buildWorld(scenario));
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  scenario.outputs.animation = false;  // two still figures per run are enough here

  const fs::path out(options.out_dir);
  auto term = std::make_shared<custom_factor::KeepClearTerm>(options.point, options.radius_m,
                                                             options.sigma_m);
  Run baseline;
  Run kept;
  try {
    fs::create_directories(out);
    std::cout << "replaying " << options.scenario << " without the term\n" << std::flush;
    baseline = replay(scenario, {}, out / "baseline", options.point);
    riskplan::ScenarioOverrides overrides;
    overrides.user_terms.push_back(term);
    std::cout << "replaying it with keep-clear of (" << options.point.x() << ", "
              << options.point.y() << "), R = " << options.radius_m << " m\n"
              << std::flush;
    kept = replay(scenario, overrides, out / "keep_clear", options.point);
  } catch (const std::exception& e) {
    std::cerr << "custom_factor: " << e.what() << "\n";
    return 2;
  }

  std::cout << "\nthe term was added to " << term->windows()
            << " optimisation windows (the first plan and every replan with a free state)\n\n";
  std::cout << std::left << std::setw(22) << "run" << std::right << std::setw(14) << "min dist, m"
            << std::setw(12) << "length, m" << std::setw(12) << "max g" << std::setw(8) << "goal"
            << std::setw(14) << "no collision"
            << "\n";
  printRow("without the term", baseline);
  printRow("with keep-clear", kept);
  std::cout << "figure of merit: minimum distance to the point " << std::setprecision(3)
            << baseline.min_distance_m << " m -> " << kept.min_distance_m
            << " m (R = " << options.radius_m << " m), path length "
            << baseline.result.metrics.path_length_m << " m -> "
            << kept.result.metrics.path_length_m << " m\n";

  if (options.plots) {
    for (const char* run : {"baseline", "keep_clear"}) {
      const std::string command = shellQuote(options.python) + " " +
                                  shellQuote(RISKPLAN_PLOT_SCRIPT) + " " +
                                  shellQuote((out / run).string()) + " --no-animation --quiet";
      if (std::system(command.c_str()) != 0) {
        std::cerr << "custom_factor: plotting failed: " << command << "\n";
        return 3;
      }
    }
    std::ostringstream compare;
    compare << shellQuote(options.python) << " " << shellQuote(COMPARE_SCRIPT) << " "
            << shellQuote(out.string()) << " --point " << options.point.x() << " "
            << options.point.y() << " --radius " << options.radius_m;
    if (std::system(compare.str().c_str()) != 0) {
      std::cerr << "custom_factor: plotting failed: " << compare.str() << "\n";
      return 3;
    }
    std::cout << "figures: " << (out / "comparison.png").string() << ", "
              << (out / "baseline/figures").string() << ", "
              << (out / "keep_clear/figures").string() << "\n";
  }

  const riskplan::EpisodeMetrics& m = kept.result.metrics;
  const bool moved = kept.min_distance_m > baseline.min_distance_m + 0.1 * options.radius_m;
  const bool clear = kept.min_distance_m >= 0.9 * options.radius_m;
  if (!moved || !clear) {
    std::cerr << "custom_factor: the term had no effect: minimum distance "
              << baseline.min_distance_m << " m -> " << kept.min_distance_m << " m\n";
    return 1;
  }
  if (!m.goal_reached || !m.collision_free) {
    std::cerr << "custom_factor: with the term the run failed (goal "
              << (m.goal_reached ? "reached" : "not reached") << ", "
              << (m.collision_free ? "no collision" : "collision") << ")\n";
    return 1;
  }
  return 0;
}
