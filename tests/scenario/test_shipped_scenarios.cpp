// Every shipped scenario, end to end, judged by the truth (true hazard and the occupancy grid
// along the executed path, not the planner's opinion):
//  - risk-aware: goal reached, no collision, max true hazard ≤ the scenario's stated bound;
//  - the same scenario with the risk factor off is exposed above α (it is built to be);
//  - metrics match the committed baseline data/expected/<name>.metrics.json within tolerance;
//  - the same scenario and seed give byte-identical metrics.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "riskplan/scenario/scenario.h"
#include "riskplan/sim/run_output.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

// Regression tolerances: a change that degrades planning beyond these fails.
constexpr double kHazardAbsTolerance = 1.0;       // hazard units
constexpr double kHazardRelTolerance = 0.05;      // of the baseline
constexpr double kLengthRelTolerance = 0.03;      // path length
constexpr double kIntegralRelTolerance = 0.10;    // ∫ g ds
constexpr double kIntegralAbsTolerance = 2.0;     // hazard units · m

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(RISKPLAN_SOURCE_DIR) / "data" / "scenarios")) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Scenario load(const std::string& name) {
  const std::string path =
      (fs::path(RISKPLAN_SOURCE_DIR) / "data" / "scenarios" / (name + ".yaml")).string();
  Scenario scenario = loadScenario(path);
  validateScenario(scenario, buildWorld(scenario));
  return scenario;
}

std::string describe(const EpisodeMetrics& m) { return metricsToJson(m, -1); }

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, RiskAwareRunIsSafeAndMatchesTheBaseline) {
  const Scenario scenario = load(GetParam());
  const EpisodeMetrics m = runScenario(scenario).metrics;
  SCOPED_TRACE(describe(m));
  EXPECT_TRUE(m.goal_reached);
  EXPECT_TRUE(m.collision_free);
  EXPECT_LE(m.max_true_hazard, scenario.expect.max_hazard);

  std::ifstream in(fs::path(RISKPLAN_SOURCE_DIR) / "data" / "expected" / (GetParam() + ".metrics.json"));
  ASSERT_TRUE(in) << "no baseline; run scripts/update_expected_metrics.sh";
  const nlohmann::json expected = nlohmann::json::parse(in);
  EXPECT_EQ(m.goal_reached, expected.at("goal_reached").get<bool>());
  EXPECT_EQ(m.collision_free, expected.at("collision_free").get<bool>());
  const double hazard = expected.at("max_true_hazard").get<double>();
  EXPECT_NEAR(m.max_true_hazard, hazard, std::max(kHazardAbsTolerance, kHazardRelTolerance * hazard));
  const double length = expected.at("path_length_m").get<double>();
  EXPECT_NEAR(m.path_length_m, length, kLengthRelTolerance * length);
  const double integral = expected.at("integrated_true_hazard").get<double>();
  EXPECT_NEAR(m.integrated_true_hazard, integral,
              std::max(kIntegralAbsTolerance, kIntegralRelTolerance * integral));
}

TEST_P(ShippedScenario, WithoutTheRiskFactorItIsExposedAboveAlpha) {
  const Scenario scenario = load(GetParam());
  if (!scenario.expect.risk_matters) GTEST_SKIP() << "scenario not built for this";
  ScenarioOverrides risk_off;
  risk_off.risk_enabled = false;
  const EpisodeMetrics m = runScenario(scenario, risk_off).metrics;
  SCOPED_TRACE(describe(m));
  EXPECT_TRUE(m.goal_reached);
  EXPECT_GT(m.max_true_hazard, scenario.risk.cost.alpha);
  EXPECT_GT(m.length_above_alpha_m, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Data, ShippedScenario, ::testing::ValuesIn(shippedScenarios()),
                         [](const auto& info) { return info.param; });

TEST(ShippedScenarios, AtLeastThePapersExperimentsAndTwoOfOurOwnAreShipped) {
  const std::vector<std::string> names = shippedScenarios();
  for (const char* required : {"experiment1_bitstar", "experiment2_car", "source_on_line", "corridor"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  EXPECT_FALSE(load("corridor").map.map_server.empty()) << "the corridor is a map_server map";
}

TEST(ShippedScenarios, SameScenarioAndSeedGiveIdenticalMetrics) {
  for (const char* name : {"source_on_line", "experiment2_car"}) {
    const Scenario scenario = load(name);
    EXPECT_EQ(metricsToJson(runScenario(scenario).metrics),
              metricsToJson(runScenario(scenario).metrics))
        << name;
  }
}

// The README's table of shipped scenarios states each one's risk-aware max g: it must be the
// committed baseline's (to the two decimals shown, or 1 %), so that it cannot go stale.
TEST(ShippedScenarios, TheReadmeTableStatesTheBaselinesMaxHazard) {
  std::ifstream readme(fs::path(RISKPLAN_SOURCE_DIR) / "README.md");
  ASSERT_TRUE(readme);
  std::map<std::string, double> stated;
  for (std::string line; std::getline(readme, line);) {
    const std::string prefix = "| `";
    const std::size_t end = line.find(".yaml`");
    if (line.rfind(prefix, 0) != 0 || end == std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(cell);
    ASSERT_GE(cells.size(), 5u) << line;  // "", scenario, what it shows, risk-aware, off
    stated[line.substr(prefix.size(), end - prefix.size())] = std::stod(cells[3]);
  }
  for (const std::string& name : shippedScenarios()) {
    ASSERT_TRUE(stated.count(name)) << name << " has no row in the README's table";
    std::ifstream in(fs::path(RISKPLAN_SOURCE_DIR) / "data" / "expected" / (name + ".metrics.json"));
    ASSERT_TRUE(in) << name;
    const double baseline = nlohmann::json::parse(in).at("max_true_hazard").get<double>();
    EXPECT_NEAR(stated[name], baseline, std::max(0.051, 0.01 * baseline)) << name;
  }
}

// A caller that built the world to validate the scenario hands it to the run: the run uses
// that world (not a second build) and its outcome is the same as when it builds its own.
TEST(ShippedScenarios, ARunTakesTheWorldItsCallerBuiltAndGivesTheSameMetrics) {
  const Scenario scenario = load("source_on_line");
  ScenarioOverrides built;
  built.world = std::make_shared<const World>(buildWorld(scenario));
  EXPECT_EQ(setupScenario(scenario, built).world.get(), built.world.get());
  EXPECT_EQ(metricsToJson(runScenario(scenario, built).metrics),
            metricsToJson(runScenario(scenario).metrics));
}

}  // namespace
}  // namespace riskplan
