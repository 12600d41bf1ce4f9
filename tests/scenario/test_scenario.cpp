// Scenario files: valid fixtures load with their values and the documented defaults; every
// file of the malformed corpus fails with the line and key its first line announces.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "riskplan/scenario/scenario.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

constexpr double kTolerance = 1e-12;

const fs::path kDataDir = fs::path(RISKPLAN_SOURCE_DIR) / "tests" / "data";
const fs::path kGoodDir = kDataDir / "scenarios_good";
const fs::path kBadDir = kDataDir / "scenarios_bad";

std::vector<fs::path> yamlFilesIn(const fs::path& directory) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Loads, builds the world and validates start and goal: the whole path a CLI run takes.
Scenario loadBuildValidate(const std::string& path) {
  Scenario scenario = loadScenario(path);
  const World world = buildWorld(scenario);
  validateScenario(scenario, world);
  return scenario;
}

// A fresh directory under the system temp directory, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("riskplan_test_scenario_" + name + "_" +
                                            std::to_string(static_cast<long>(::getpid())))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path write(const std::string& relative, const std::string& contents) const {
    const fs::path file = path_ / relative;
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << contents;
    return file;
  }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------------------------------------
// Valid fixtures.

TEST(ScenarioGood, MinimalFixtureTakesTheDocumentedDefaults) {
  const std::string path = (kGoodDir / "minimal.yaml").string();
  const Scenario s = loadScenario(path);
  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.name, "minimal");  // the file stem
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.seed, 0u);
  EXPECT_EQ(s.world.bounds.min, Eigen::Vector2d(0, 0));
  EXPECT_EQ(s.world.bounds.max, Eigen::Vector2d(10, 10));
  EXPECT_DOUBLE_EQ(s.world.resolution, 0.05);
  EXPECT_TRUE(s.map.obstacles.circles.empty());
  EXPECT_TRUE(s.map.obstacles.rectangles.empty());
  EXPECT_TRUE(s.map.obstacles.polygons.empty());
  EXPECT_TRUE(s.map.map_server.empty());
  EXPECT_EQ(s.map.grid.width(), 0);
  EXPECT_EQ(s.robot.type, RobotType::kPoint);
  ASSERT_EQ(s.robot.spheres.size(), 1u);
  EXPECT_DOUBLE_EQ(s.robot.spheres[0].radius, 0.2);
  EXPECT_EQ(s.robot.spheres[0].offset, Eigen::Vector2d::Zero());
  EXPECT_FALSE(s.robot.max_speed_mps.has_value());
  EXPECT_EQ(s.start.position, Eigen::Vector2d(1, 1));
  EXPECT_EQ(s.goal.position, Eigen::Vector2d(9, 9));
  EXPECT_DOUBLE_EQ(s.start.heading_rad, 0.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.25);
  EXPECT_DOUBLE_EQ(s.duration_s, 10.0);
  EXPECT_TRUE(s.hazard_sources.empty());
  EXPECT_DOUBLE_EQ(s.sensor.noise_variance, 0.5);
  EXPECT_DOUBLE_EQ(s.sensor.spacing, 0.0);
  const GpHyperparameters gp_defaults;
  // Not the library's 400: the scenario default keeps the prior risk of unexplored space under
  // the default α, so a scenario that leaves gp out can move (docs/scenarios.md, gp).
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.signal_variance, 196.0);
  EXPECT_LT(priorRisk(s), s.risk.cost.alpha);
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.length_scale, gp_defaults.length_scale);
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.noise_variance, s.sensor.noise_variance);
  EXPECT_EQ(s.gp.fit_period, 0);
  EXPECT_TRUE(s.risk.enabled);
  EXPECT_EQ(s.risk.cost.metric, RiskMetricKind::kConditionalValueAtRisk);
  EXPECT_DOUBLE_EQ(s.risk.cost.beta, 0.05);
  EXPECT_DOUBLE_EQ(s.risk.cost.alpha, 30.0);
  EXPECT_DOUBLE_EQ(s.risk.cost.gamma, 0.1);
  EXPECT_EQ(s.risk.cost.gradient_form, RiskGradientForm::kExact);
  EXPECT_DOUBLE_EQ(s.risk.sigma, 0.1);
  EXPECT_EQ(s.planner.type, PlannerKind::kIgpmp2);
  EXPECT_EQ(s.planner.igpmp2.intervals, 50);
  EXPECT_DOUBLE_EQ(s.planner.igpmp2.qc, 1.0);
  EXPECT_DOUBLE_EQ(s.planner.igpmp2.obstacle_sigma, 0.1);
  EXPECT_DOUBLE_EQ(s.planner.igpmp2.obstacle_epsilon, 0.3);
  EXPECT_EQ(s.planner.igpmp2.interpolation_points, 5);
  EXPECT_DOUBLE_EQ(s.planner.igpmp2.nonholonomic_sigma, 1e-2);
  EXPECT_DOUBLE_EQ(s.planner.igpmp2.velocity_sigma, 0.1);
  EXPECT_EQ(s.planner.igpmp2.max_iterations, 100);
  EXPECT_EQ(s.planner.igpmp2.linear_solver, ceres::SPARSE_NORMAL_CHOLESKY);
  EXPECT_DOUBLE_EQ(s.planner.bitstar.budget_s, 3.0);
  EXPECT_EQ(s.planner.bitstar.max_iterations, 0);
  EXPECT_DOUBLE_EQ(s.planner.bitstar.edge_resolution, 0.05);
  EXPECT_NEAR(s.planner.bitstar.trigger_beta, 0.025, kTolerance);  // β/2, the library default
  EXPECT_EQ(s.planner.bitstar.samples_per_batch, 100);
  EXPECT_TRUE(s.outputs.snapshot_steps.empty());
  EXPECT_EQ(s.outputs.snapshot_count, 4);
  EXPECT_FALSE(s.outputs.animation);
  EXPECT_DOUBLE_EQ(s.outputs.field_resolution, 0.1);
  EXPECT_DOUBLE_EQ(s.expect.max_hazard, s.risk.cost.alpha);
  EXPECT_FALSE(s.expect.risk_matters);
}

TEST(ScenarioGood, FullFixtureReadsEveryKey) {
  const Scenario s = loadScenario((kGoodDir / "full.yaml").string());
  EXPECT_EQ(s.name, "full_fixture");
  EXPECT_EQ(s.description,
            "Car among three kinds of obstacle, two hazard sources, BIT* settings too.");
  EXPECT_EQ(s.seed, UINT64_MAX);
  EXPECT_EQ(s.world.bounds.min, Eigen::Vector2d(-2, -1));
  EXPECT_EQ(s.world.bounds.max, Eigen::Vector2d(12, 9));
  EXPECT_DOUBLE_EQ(s.world.resolution, 0.1);

  ASSERT_EQ(s.map.obstacles.circles.size(), 1u);
  EXPECT_EQ(s.map.obstacles.circles[0].centre, Eigen::Vector2d(5, 4));
  EXPECT_DOUBLE_EQ(s.map.obstacles.circles[0].radius, 1.0);
  ASSERT_EQ(s.map.obstacles.rectangles.size(), 1u);
  EXPECT_EQ(s.map.obstacles.rectangles[0].centre, Eigen::Vector2d(8, 2));
  EXPECT_EQ(s.map.obstacles.rectangles[0].size, Eigen::Vector2d(1, 2));
  EXPECT_DOUBLE_EQ(s.map.obstacles.rectangles[0].yaw_rad, 0.5);
  ASSERT_EQ(s.map.obstacles.polygons.size(), 1u);
  ASSERT_EQ(s.map.obstacles.polygons[0].vertices.size(), 3u);
  EXPECT_EQ(s.map.obstacles.polygons[0].vertices[2], Eigen::Vector2d(2, 8));

  EXPECT_EQ(s.robot.type, RobotType::kCar);
  ASSERT_EQ(s.robot.spheres.size(), 2u);
  EXPECT_DOUBLE_EQ(s.robot.spheres[0].radius, 0.3);
  EXPECT_EQ(s.robot.spheres[0].offset, Eigen::Vector2d(0.25, 0));
  EXPECT_DOUBLE_EQ(s.robot.spheres[1].radius, 0.25);
  EXPECT_EQ(s.robot.spheres[1].offset, Eigen::Vector2d(-0.25, 0));
  ASSERT_TRUE(s.robot.max_speed_mps.has_value());
  EXPECT_DOUBLE_EQ(*s.robot.max_speed_mps, 1.5);

  EXPECT_EQ(s.start.position, Eigen::Vector2d(0, 0));
  EXPECT_DOUBLE_EQ(s.start.heading_rad, 0.7);
  EXPECT_EQ(s.goal.position, Eigen::Vector2d(10, 8));
  EXPECT_DOUBLE_EQ(s.goal.heading_rad, -1.5);
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.4);
  EXPECT_DOUBLE_EQ(s.duration_s, 25.0);

  ASSERT_EQ(s.hazard_sources.size(), 2u);
  const HazardSource& a = s.hazard_sources[0];
  EXPECT_DOUBLE_EQ(a.gain, 80.0);
  EXPECT_EQ(a.centre, Eigen::Vector2d(4, 6));
  EXPECT_DOUBLE_EQ(a.width_x, 1.2);
  EXPECT_DOUBLE_EQ(a.width_y, 0.8);
  EXPECT_DOUBLE_EQ(a.phase, 0.25);
  EXPECT_DOUBLE_EQ(a.orbit_radius, 1.0);
  const HazardSource defaults;  // the second source gives only its centre
  const HazardSource& b = s.hazard_sources[1];
  EXPECT_EQ(b.centre, Eigen::Vector2d(9, 5));
  EXPECT_DOUBLE_EQ(b.gain, defaults.gain);
  EXPECT_DOUBLE_EQ(b.width_x, defaults.width_x);
  EXPECT_DOUBLE_EQ(b.width_y, defaults.width_y);
  EXPECT_DOUBLE_EQ(b.phase, defaults.phase);
  EXPECT_DOUBLE_EQ(b.orbit_radius, defaults.orbit_radius);

  EXPECT_DOUBLE_EQ(s.sensor.noise_variance, 0.3);
  EXPECT_DOUBLE_EQ(s.sensor.spacing, 0.2);
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.signal_variance, 200.0);
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.length_scale, 1.5);
  EXPECT_DOUBLE_EQ(s.gp.hyperparameters.noise_variance, 0.4);  // stated, not the sensor's
  EXPECT_EQ(s.gp.fit_period, 10);

  EXPECT_FALSE(s.risk.enabled);
  EXPECT_EQ(s.risk.cost.metric, RiskMetricKind::kValueAtRisk);
  EXPECT_DOUBLE_EQ(s.risk.cost.beta, 0.2);
  EXPECT_DOUBLE_EQ(s.risk.cost.alpha, 10.0);
  EXPECT_DOUBLE_EQ(s.risk.cost.gamma, 0.5);
  EXPECT_EQ(s.risk.cost.gradient_form, RiskGradientForm::kConservative);
  EXPECT_DOUBLE_EQ(s.risk.sigma, 0.05);

  EXPECT_EQ(s.planner.type, PlannerKind::kIgpmp2);
  const Igpmp2Settings& g = s.planner.igpmp2;
  EXPECT_EQ(g.intervals, 80);
  EXPECT_DOUBLE_EQ(g.qc, 2.0);
  EXPECT_DOUBLE_EQ(g.obstacle_sigma, 0.05);
  EXPECT_DOUBLE_EQ(g.obstacle_epsilon, 0.2);
  EXPECT_EQ(g.interpolation_points, 7);
  EXPECT_DOUBLE_EQ(g.nonholonomic_sigma, 0.002);
  EXPECT_DOUBLE_EQ(g.velocity_sigma, 0.3);
  EXPECT_EQ(g.max_iterations, 40);
  EXPECT_EQ(g.linear_solver, ceres::DENSE_QR);
  const BitStarSettings& t = s.planner.bitstar;
  EXPECT_DOUBLE_EQ(t.budget_s, 1.5);
  EXPECT_EQ(t.max_iterations, 500);
  EXPECT_DOUBLE_EQ(t.edge_resolution, 0.02);
  EXPECT_DOUBLE_EQ(t.trigger_beta, 0.1);
  EXPECT_EQ(t.samples_per_batch, 200);

  EXPECT_EQ(s.outputs.snapshot_steps, (std::vector<int>{0, 5, 12}));
  EXPECT_EQ(s.outputs.snapshot_count, 0);
  EXPECT_TRUE(s.outputs.animation);
  EXPECT_DOUBLE_EQ(s.outputs.field_resolution, 0.25);
  EXPECT_DOUBLE_EQ(s.expect.max_hazard, 12.5);
  EXPECT_TRUE(s.expect.risk_matters);
}

TEST(ScenarioGood, EveryGoodFixtureLoadsBuildsAndValidates) {
  const std::vector<fs::path> files = yamlFilesIn(kGoodDir);
  ASSERT_GE(files.size(), 3u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    EXPECT_NO_THROW(loadBuildValidate(file.string()));
  }
}

// scenarioYaml writes a file that loads back to the same scenario: every shipped scenario and
// good fixture, written, read back and written again, gives the same text, and the values a
// run depends on are equal field by field.
TEST(ScenarioWriter, EveryScenarioWrittenOutLoadsBackToTheSameScenario) {
  TempDir dir("writer");
  std::vector<fs::path> files = yamlFilesIn(kGoodDir);
  for (const fs::path& f : yamlFilesIn(fs::path(RISKPLAN_SOURCE_DIR) / "data" / "scenarios")) {
    files.push_back(f);
  }
  ASSERT_GE(files.size(), 6u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const Scenario original = loadScenario(file.string());
    const std::string text = scenarioYaml(original, "a header line\nand a second");
    EXPECT_EQ(text.rfind("# a header line\n# and a second\n", 0), 0u);
    const fs::path written = dir.write(file.filename().string(), text);
    Scenario back;
    ASSERT_NO_THROW(back = loadScenario(written.string()));
    EXPECT_EQ(scenarioYaml(back, "a header line\nand a second"), text);
    EXPECT_EQ(back.name, original.name);
    EXPECT_EQ(back.seed, original.seed);
    EXPECT_EQ(back.world.bounds.min, original.world.bounds.min);
    EXPECT_EQ(back.world.bounds.max, original.world.bounds.max);
    EXPECT_EQ(back.map.grid.width(), original.map.grid.width());
    EXPECT_EQ(back.start.position, original.start.position);
    EXPECT_EQ(back.goal.heading_rad, original.goal.heading_rad);
    ASSERT_EQ(back.hazard_sources.size(), original.hazard_sources.size());
    for (std::size_t i = 0; i < back.hazard_sources.size(); ++i) {
      EXPECT_EQ(back.hazard_sources[i].peak(), original.hazard_sources[i].peak());
      EXPECT_EQ(back.hazard_sources[i].gain, original.hazard_sources[i].gain);
    }
    EXPECT_EQ(back.gp.hyperparameters.noise_variance, original.gp.hyperparameters.noise_variance);
    EXPECT_EQ(back.risk.cost.beta, original.risk.cost.beta);
    EXPECT_EQ(back.risk.alpha_plan.has_value(), original.risk.alpha_plan.has_value());
    EXPECT_EQ(back.planner.bitstar.trigger_beta, original.planner.bitstar.trigger_beta);
    EXPECT_EQ(back.planner.igpmp2.intervals, original.planner.igpmp2.intervals);
    EXPECT_EQ(back.expect.max_hazard, original.expect.max_hazard);
    EXPECT_EQ(back.outputs.snapshot_steps, original.outputs.snapshot_steps);
  }
}

// docs/scenarios.md shows full.yaml as its full example; the two must not drift apart.
TEST(ScenarioGood, DocumentedFullExampleIsTheFullFixture) {
  std::ifstream doc(fs::path(RISKPLAN_SOURCE_DIR) / "docs" / "scenarios.md");
  ASSERT_TRUE(doc) << "docs/scenarios.md is missing";
  std::string line;
  while (std::getline(doc, line) && line != "## Full example") {
  }
  while (std::getline(doc, line) && line != "```yaml") {
  }
  std::string documented;
  while (std::getline(doc, line) && line != "```") documented += line + "\n";
  std::ifstream fixture(kGoodDir / "full.yaml");
  std::string expected;
  while (std::getline(fixture, line)) {
    if (line.rfind("#", 0) != 0) expected += line + "\n";
  }
  EXPECT_FALSE(documented.empty());
  EXPECT_EQ(documented, expected);
}

TEST(ScenarioGood, LocationsPointAtTheWrittenKeys) {
  const Scenario s = loadScenario((kGoodDir / "full.yaml").string());
  // Lines and columns of full.yaml, 1-based.
  const SourceLocation beta = s.locate("risk.beta");
  EXPECT_EQ(beta.file, s.file);
  EXPECT_EQ(beta.line, 37);
  EXPECT_EQ(beta.column, 3);
  EXPECT_EQ(s.locate("goal").line, 23);
  EXPECT_EQ(s.locate("map.circles[0]").line, 11);
  EXPECT_EQ(s.locate("hazard.sources[1].centre").line, 31);
  EXPECT_EQ(s.locate("goal.position[1]").line, 24);
  // An unwritten key falls back to its nearest written ancestor.
  EXPECT_EQ(s.locate("robot.spheres[1].nothing").line, s.locate("robot.spheres[1]").line);
  EXPECT_EQ(s.locate("no_such_section.key").line, s.locate("").line);
}

TEST(ScenarioGood, SnapshotCountAndShortFormsAreRead) {
  const TempDir dir("snapshots");
  const fs::path file = dir.write("count.yaml",
                                  "world: {min: [0, 0], max: [4, 3]}\n"
                                  "start: {position: [1, 1]}\n"
                                  "goal: {position: [3, 2]}\n"
                                  "outputs: {snapshots: 7}\n"
                                  "risk: {beta: 0.2, alpha: 12}\n"
                                  "planner: {igpmp2: {intervals: 0x10}}\n");
  const Scenario s = loadScenario(file.string());
  EXPECT_TRUE(s.outputs.snapshot_steps.empty());
  EXPECT_EQ(s.outputs.snapshot_count, 7);
  EXPECT_NEAR(s.planner.bitstar.trigger_beta, 0.2 / 2.0, kTolerance);  // follows beta
  EXPECT_DOUBLE_EQ(s.expect.max_hazard, 12.0);                         // follows alpha
  EXPECT_EQ(s.planner.igpmp2.intervals, 16);
}

TEST(ScenarioGood, BuildWorldRasterisesPrimitivesOverTheBounds) {
  const Scenario s = loadScenario((kGoodDir / "full.yaml").string());
  const World world = buildWorld(s);
  EXPECT_EQ(world.bounds.min, s.world.bounds.min);
  EXPECT_EQ(world.bounds.max, s.world.bounds.max);
  EXPECT_EQ(world.occupancy.width(), 140);  // 14 m / 0.1 m, not one more for rounding
  EXPECT_EQ(world.occupancy.height(), 100);
  EXPECT_DOUBLE_EQ(world.occupancy.resolution(), 0.1);
  EXPECT_EQ(world.occupancy.origin(), s.world.bounds.min);
  // The cell containing a point: index = floor((p − origin)/res).
  auto occupied_at = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d u = (p - world.occupancy.origin()) / world.occupancy.resolution();
    return world.occupancy.occupied(static_cast<int>(std::floor(u.x())),
                                    static_cast<int>(std::floor(u.y())));
  };
  EXPECT_TRUE(occupied_at({5.02, 4.02}));   // circle centre
  EXPECT_TRUE(occupied_at({8.02, 2.02}));   // rectangle centre
  EXPECT_TRUE(occupied_at({2.02, 6.52}));   // inside the polygon
  EXPECT_FALSE(occupied_at({0.02, 0.02}));  // start
  EXPECT_FALSE(occupied_at({6.52, 4.02}));  // 1.5 m from the circle centre
  EXPECT_LT(world.sdf.distance({5.0, 4.0}), 0.0);
  EXPECT_GT(world.sdf.distance({0.0, 0.0}), 0.0);
}

TEST(ScenarioGood, MapServerPathIsRelativeToTheScenarioAndGivesTheBounds) {
  // A 20 × 10 binary PGM at 0.1 m: free (254) except a 4 × 4 block of occupied (0) pixels at
  // image columns 8–11, rows 2–5 (top row first), i.e. grid rows 4–7.
  constexpr int kWidth = 20;
  constexpr int kHeight = 10;
  std::string pixels(kWidth * kHeight, static_cast<char>(254));
  for (int row = 2; row < 6; ++row) {
    for (int col = 8; col < 12; ++col) pixels[row * kWidth + col] = 0;
  }
  const TempDir dir("map_server");
  dir.write("maps/block.pgm", "P5\n20 10\n255\n" + pixels);
  dir.write("maps/block.yaml",
            "image: block.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const fs::path file = dir.write("scenarios/map.yaml",
                                  "map: {map_server: ../maps/block.yaml}\n"
                                  "start: {position: [-0.5, 2.5]}\n"
                                  "goal: {position: [0.5, 2.5]}\n");
  const Scenario s = loadBuildValidate(file.string());
  EXPECT_EQ(fs::path(s.map.map_server), (dir.path() / "maps" / "block.yaml").lexically_normal());
  EXPECT_NEAR(s.world.resolution, 0.1, kTolerance);
  EXPECT_NEAR((s.world.bounds.min - Eigen::Vector2d(-1.0, 2.0)).norm(), 0.0, kTolerance);
  EXPECT_NEAR((s.world.bounds.max - Eigen::Vector2d(1.0, 3.0)).norm(), 0.0, kTolerance);
  const World world = buildWorld(s);
  EXPECT_EQ(world.occupancy.width(), kWidth);
  EXPECT_EQ(world.occupancy.height(), kHeight);
  EXPECT_TRUE(world.occupancy.occupied(8, 4));
  EXPECT_FALSE(world.occupancy.occupied(7, 4));

  // The start moved onto the block is caught at the start key's line.
  const fs::path blocked = dir.write("scenarios/blocked.yaml",
                                     "map: {map_server: ../maps/block.yaml}\n"
                                     "start: {position: [-0.5, 2.5]}\n"
                                     "goal: {position: [0.0, 2.6]}\n");
  try {
    loadBuildValidate(blocked.string());
    FAIL() << "a goal on the occupied block was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.location().line, 3) << e.what();
    EXPECT_EQ(e.keyPath(), "goal") << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Errors outside the corpus.

TEST(ScenarioErrorFormat, WhatIsFileLineColumnKeyMessage) {
  const ScenarioError e({"data/x.yaml", 12, 5}, "risk.beta", "must be in (0, 1),\ngot 1.5");
  EXPECT_STREQ(e.what(), "data/x.yaml:12:5: risk.beta: must be in (0, 1), got 1.5");
  EXPECT_EQ(e.message(), "must be in (0, 1), got 1.5");
  const ScenarioError no_line({"data/x.yaml", 0, 0}, "", "cannot open");
  EXPECT_STREQ(no_line.what(), "data/x.yaml: cannot open");
}

TEST(ScenarioErrorFormat, MissingFileNamesThePath) {
  const std::string path = (kBadDir / "no_such_scenario.yaml").string();
  try {
    loadScenario(path);
    FAIL() << "a missing file was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open scenario file: no such file");
  }
}

TEST(ScenarioErrorFormat, ZeroByteFileAndDirectoryAreRejected) {
  const TempDir dir("empty");
  const fs::path empty = dir.write("empty.yaml", "");
  try {
    loadScenario(empty.string());
    FAIL() << "an empty file was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.location().line, 1);
    EXPECT_NE(std::string(e.what()).find("the file is empty"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadScenario(dir.path().string()), ScenarioError);
}

TEST(ScenarioChecks, ScenarioBuiltInCodeIsCheckedWithoutLocations) {
  Scenario s;
  s.file = "in-code";
  EXPECT_NO_THROW(checkScenarioValues(s));
  s.risk.cost.beta = 1.0;
  try {
    checkScenarioValues(s);
    FAIL() << "beta = 1 was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "in-code: risk.beta: must be in (0, 1), got 1");
  }
  s.risk.cost.beta = 0.05;
  s.map.obstacles.circles.push_back({Eigen::Vector2d(1, 1), std::nan("")});
  EXPECT_THROW(checkScenarioValues(s), ScenarioError);
}

TEST(ScenarioChecks, ValidateAcceptsClearPosesAndRejectsABlockedOne) {
  Scenario s;
  s.start.position = {1, 1};
  s.goal.position = {9, 9};
  s.map.obstacles.circles.push_back({Eigen::Vector2d(5, 5), 1.0});
  EXPECT_NO_THROW(validateScenario(s, buildWorld(s)));
  // Clearance of a 0.2 m sphere 1.25 m from the centre of a 1 m circle is about 0.05 m: free.
  s.goal.position = {6.25, 5.0};
  EXPECT_NO_THROW(validateScenario(s, buildWorld(s)));
  s.goal.position = {6.1, 5.0};
  EXPECT_THROW(validateScenario(s, buildWorld(s)), ScenarioError);
}

// ---------------------------------------------------------------------------------------------
// The malformed corpus: the first line of each file is
//   # expect: <line> <key.path or -> <fragment of the message>
// and loading (plus building and validating) must throw a ScenarioError whose what() is
//   <file>:<line>:<column>: <key.path>: <message containing the fragment>
// (no key part for "-").

struct Expectation {
  int line = 0;
  std::string key;  // empty for "-"
  std::string fragment;
};

Expectation readExpectation(const fs::path& file) {
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  const std::string marker = "# expect: ";
  if (first.rfind(marker, 0) != 0) {
    ADD_FAILURE() << file << ": first line must start with '" << marker << "'";
    return {};
  }
  std::istringstream fields(first.substr(marker.size()));
  Expectation expectation;
  fields >> expectation.line >> expectation.key;
  std::getline(fields >> std::ws, expectation.fragment);
  if (expectation.key == "-") expectation.key.clear();
  EXPECT_GT(expectation.line, 0) << file << ": bad expectation line '" << first << "'";
  return expectation;
}

class BadScenario : public testing::TestWithParam<fs::path> {};

TEST_P(BadScenario, FailsWithTheAnnouncedLineKeyAndMessage) {
  const fs::path file = GetParam();
  const Expectation expected = readExpectation(file);
  try {
    loadBuildValidate(file.string());
    FAIL() << file << " was accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    const std::string prefix = file.string() + ":" + std::to_string(expected.line) + ":";
    ASSERT_EQ(what.rfind(prefix, 0), 0u) << "expected '" << prefix << "…', got: " << what;
    EXPECT_EQ(e.location().file, file.string());
    EXPECT_EQ(e.location().line, expected.line) << what;
    EXPECT_GT(e.location().column, 0) << what;
    EXPECT_EQ(e.keyPath(), expected.key) << what;
    const std::string location = prefix + std::to_string(e.location().column) + ": " +
                                 (expected.key.empty() ? "" : expected.key + ": ");
    EXPECT_EQ(what.rfind(location, 0), 0u) << "expected '" << location << "…', got: " << what;
    EXPECT_NE(e.message().find(expected.fragment), std::string::npos)
        << "expected the message to contain '" << expected.fragment << "', got: " << what;
  } catch (const std::exception& e) {
    FAIL() << file << " threw something other than ScenarioError: " << e.what();
  }
}

std::string testName(const testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadScenario, testing::ValuesIn(yamlFilesIn(kBadDir)), testName);

TEST(BadScenarioCorpus, HasAtLeastTwentyFiles) { EXPECT_GE(yamlFilesIn(kBadDir).size(), 20u); }

}  // namespace
}  // namespace riskplan
