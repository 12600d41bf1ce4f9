// The run directory's GP fields (docs/run_directory.md): a replay writes, beside every belief
// grid r_β, the GP's mean μ and standard deviation σ on the same grid; they are the GP's own
// posterior (rebuilt here from samples.csv), σ ≥ 0, and r_β = μ + c_β σ cell by cell.
// steps.csv's trigger_count counts BIT*'s triggers as triggers.csv lists them.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

// μ and σ are written rounded to 1e-4 hazard units (run_output.cpp), r_β to 9 digits.
constexpr double kGpFieldTolerance = 1.5e-4;
// samples.csv holds z to 9 significant digits: the rebuilt GP differs by about that much.
constexpr double kRebuiltGpTolerance = 1e-3;

using Table = std::vector<std::vector<std::string>>;

Table readCsv(const fs::path& path, bool header, std::vector<std::string>* names = nullptr) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  Table rows;
  std::string line;
  bool first = header;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream stream(line);
    std::string cell;
    while (std::getline(stream, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (first) {
      if (names) *names = cells;
      first = false;
      continue;
    }
    rows.push_back(cells);
  }
  return rows;
}

std::vector<std::vector<double>> readField(const fs::path& path) {
  std::vector<std::vector<double>> field;
  for (const auto& row : readCsv(path, false)) {
    std::vector<double> values;
    for (const std::string& cell : row) values.push_back(std::stod(cell));
    field.push_back(values);
  }
  return field;
}

std::string stepName(const char* prefix, int step) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%s_step_%04d.csv", prefix, step);
  return buffer;
}

fs::path freshDirectory(const std::string& name) {
  std::string pattern = (fs::temp_directory_path() / ("riskplan_" + name + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  fs::remove_all(pattern);  // replayScenario creates it
  return pattern;
}

class RunOutputGpFields : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(loadScenario(
        (fs::path(RISKPLAN_SOURCE_DIR) / "data" / "scenarios" / "experiment1_bitstar.yaml")
            .string()));
    validateScenario(*scenario_, buildWorld(*scenario_));
    out_ = new fs::path(freshDirectory("run_output"));
    ReplayOptions options;
    options.out_dir = out_->string();
    replayScenario(*scenario_, options);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*out_);
    delete out_;
    delete scenario_;
  }
  static Scenario* scenario_;
  static fs::path* out_;
};

Scenario* RunOutputGpFields::scenario_ = nullptr;
fs::path* RunOutputGpFields::out_ = nullptr;

TEST_F(RunOutputGpFields, EveryBeliefGridHasMeanAndSigmaWithRiskEqualToMeanPlusCSigma) {
  ASSERT_EQ(scenario_->gp.fit_period, 0) << "the GP must keep its hyperparameters";
  const RiskMetric metric(scenario_->risk.cost.metric, scenario_->risk.cost.beta);
  const double c = metric.coefficient();
  ASSERT_GT(c, 0.0);
  int beliefs = 0;
  for (const auto& entry : fs::directory_iterator(*out_ / "fields")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("belief_step_", 0) != 0) continue;
    ++beliefs;
    const int step = std::stoi(name.substr(12, name.size() - 16));
    SCOPED_TRACE(name);
    const auto risk = readField(entry.path());
    const auto mean = readField(*out_ / "fields" / stepName("mean", step));
    const auto sigma = readField(*out_ / "fields" / stepName("sigma", step));
    ASSERT_EQ(mean.size(), risk.size());
    ASSERT_EQ(sigma.size(), risk.size());
    for (std::size_t j = 0; j < risk.size(); ++j) {
      ASSERT_EQ(mean[j].size(), risk[j].size());
      ASSERT_EQ(sigma[j].size(), risk[j].size());
      for (std::size_t i = 0; i < risk[j].size(); ++i) {
        ASSERT_GE(sigma[j][i], 0.0) << "cell " << i << "," << j;
        ASSERT_NEAR(risk[j][i], mean[j][i] + c * sigma[j][i], (1.0 + c) * kGpFieldTolerance)
            << "cell " << i << "," << j;
      }
    }
  }
  EXPECT_GT(beliefs, 10);
}

TEST_F(RunOutputGpFields, MeanAndSigmaAreTheGpPosteriorAtGridPoints) {
  std::ifstream grid_in(*out_ / "fields" / "grid.json");
  const nlohmann::json grid = nlohmann::json::parse(grid_in);
  const double x0 = grid["x0"], y0 = grid["y0"], dx = grid["dx"];
  const int nx = grid["nx"], ny = grid["ny"];
  std::vector<std::string> names;
  const Table samples = readCsv(*out_ / "samples.csv", true, &names);
  ASSERT_EQ(names, (std::vector<std::string>{"step", "x", "y", "z"}));
  const Table steps = readCsv(*out_ / "steps.csv", true);
  ASSERT_GT(steps.size(), 4u);
  const int last = std::stoi(steps.back()[0]);
  for (const int step : {0, last / 3, last}) {
    SCOPED_TRACE("step " + std::to_string(step));
    GaussianProcess gp(scenario_->gp.hyperparameters);
    for (const auto& s : samples) {
      if (std::stoi(s[0]) <= step) gp.addSample({std::stod(s[1]), std::stod(s[2])}, std::stod(s[3]));
    }
    const auto mean = readField(*out_ / "fields" / stepName("mean", step));
    const auto sigma = readField(*out_ / "fields" / stepName("sigma", step));
    ASSERT_EQ(static_cast<int>(mean.size()), ny);
    // Corners, the centre and cells next to the start (where the samples are).
    for (const auto& [i, j] : std::vector<std::pair<int, int>>{
             {0, 0}, {nx - 1, ny - 1}, {nx / 2, ny / 2}, {10, 10}, {12, 9}, {nx / 3, 2 * ny / 3}}) {
      const GpPrediction p = gp.predict({x0 + i * dx, y0 + j * dx}, false);
      EXPECT_NEAR(mean[j][i], p.mean, kRebuiltGpTolerance) << "mu at cell " << i << "," << j;
      EXPECT_NEAR(sigma[j][i], p.stddev, kRebuiltGpTolerance) << "sigma at cell " << i << "," << j;
    }
  }
}

TEST_F(RunOutputGpFields, StepsCsvCountsTheTriggersOfTriggersCsv) {
  std::vector<std::string> names;
  const Table steps = readCsv(*out_ / "steps.csv", true, &names);
  const auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == name) return k;
    }
    ADD_FAILURE() << "steps.csv has no column " << name;
    return std::size_t{0};
  };
  const std::size_t step_col = column("step"), triggered_col = column("triggered"),
                    count_col = column("trigger_count");
  std::map<int, int> trigger_steps;  // step -> triggers at it
  for (const auto& row : readCsv(*out_ / "triggers.csv", true)) ++trigger_steps[std::stoi(row[0])];
  ASSERT_FALSE(trigger_steps.empty()) << "experiment 1 replans on triggers";
  int count = 0;
  for (const auto& row : steps) {
    ASSERT_EQ(row.size(), names.size());
    const int step = std::stoi(row[step_col]);
    const int fired = trigger_steps.count(step) ? trigger_steps[step] : 0;
    count += fired;
    EXPECT_EQ(std::stoi(row[triggered_col]), fired) << "step " << step;
    EXPECT_EQ(std::stoi(row[count_col]), count) << "step " << step;
  }
}

}  // namespace
}  // namespace riskplan
