// Campaigns: a 4-episode campaign runs end to end (rows, summaries, oracle ratios); a resumed
// campaign runs only the missing (episode, variant) pairs and gives the same rows; 1 and 2
// threads give identical deterministic columns; episodes are a pure function of (seed, index)
// and honour their rules; the oracle's truth GP reproduces g; campaign files are parsed
// strictly with file:line:key errors; the CLI maps bad input to status 2.

#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "riskplan/eval/campaign.h"
#include "csv_test_utils.h"
#include "commands.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

constexpr double kTolerance = 1e-12;
// Max |μ − g| of the truth GP over a dense grid, hazard units: the lattice at 0.75 ℓ_o
// interpolates the sources (gains up to 120) to ~1e-2 (measured 0.009 for two sources).
constexpr double kTruthTolerance = 0.05;

// A small, fast family: point robot in an 8 m × 8 m field, 12 support states, one or two
// sources near the start–goal line.
const char* const kBaseScenario = R"(name: tiny
seed: 3
world: {min: [0, 0], max: [8, 8], resolution: 0.1}
map:
  circles:
    - centre: [6.5, 1.5]
      radius: 0.5
robot: {type: point, spheres: [{radius: 0.2, offset: [0, 0]}]}
start: {position: [1, 1]}
goal: {position: [7, 7]}
duration: 8
hazard:
  sources:
    - centre: [4, 2.5]
gp: {signal_variance: 100, length_scale: 1.0}
risk: {metric: cvar, beta: 0.05, alpha: 30, gamma: 0.1}
planner:
  type: igpmp2
  igpmp2: {intervals: 12, interpolation_points: 3, max_iterations: 40}
)";

std::string campaignText(int episodes, int seed) {
  return "name: tiny_campaign\n"
         "base_scenario: base.yaml\n"
         "episodes: " +
         std::to_string(episodes) +
         "\n"
         "seed: " +
         std::to_string(seed) +
         "\n"
         "start:\n"
         "  position: {min: [0.5, 0.5], max: [1.5, 3.0]}\n"
         "goal:\n"
         "  position: {min: [6.5, 4.5], max: [7.5, 7.5]}\n"
         "min_distance: 5\n"
         "hazard:\n"
         "  sources: {min: 1, max: 2}\n"
         "  centre: {min: [3, 2], max: [5, 5]}\n"
         "  gain: {min: 60, max: 120}\n"
         "  width: {min: [0.8, 0.8], max: [1.2, 1.2]}\n"
         "  near_line: 1.0\n"
         "variants:\n"
         "  - name: cvar\n"
         "    planner: {type: igpmp2}\n"
         "    risk: {enabled: true, metric: cvar}\n"
         "  - name: bitstar\n"
         "    planner:\n"
         "      type: bitstar\n"
         "      bitstar: {max_iterations: 60, budget_s: 60, samples_per_batch: 50}\n"
         "  - name: oracle\n"
         "    planner: {type: oracle}\n";
}

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      // The pid keeps parallel test processes (ctest -j) out of each other's directories.
      : path_(fs::temp_directory_path() / ("riskplan_test_campaign_" + name + "_" +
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

using test_csv::lines;
using test_csv::readFile;
using test_csv::splitComma;

// The CSV without its wall-clock columns, one string per line (header first).
std::vector<std::string> deterministicColumns(const fs::path& csv) {
  const std::vector<std::string> all = lines(readFile(csv));
  EXPECT_FALSE(all.empty()) << csv;
  if (all.empty()) return {};
  const std::vector<std::string> header = splitComma(all.front());
  std::vector<bool> keep;
  for (const std::string& column : header) {
    keep.push_back(std::find(kCampaignTimingColumns.begin(), kCampaignTimingColumns.end(),
                             column) == kCampaignTimingColumns.end());
  }
  std::vector<std::string> out;
  for (const std::string& line : all) {
    const std::vector<std::string> fields = splitComma(line);
    EXPECT_EQ(fields.size(), header.size()) << line;
    std::string kept;
    for (std::size_t i = 0; i < fields.size() && i < keep.size(); ++i) {
      if (keep[i]) kept += fields[i] + ",";
    }
    out.push_back(kept);
  }
  return out;
}

// One 4-episode campaign run with 1 thread, shared by the tests that inspect its results.
class CampaignRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("suite");
    dir_->write("base.yaml", kBaseScenario);
    config_path_ = dir_->write("campaign.yaml", campaignText(4, 5)).string();
    config_ = new CampaignConfig(loadCampaign(config_path_));
    CampaignRunOptions options;
    options.out_dir = (dir_->path() / "one_thread").string();
    options.threads = 1;
    options.progress = [](const CampaignProgress& p) { progress_calls_.push_back(p); };
    report_ = new CampaignRunReport(runCampaign(*config_, options));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete config_;
    delete dir_;
  }
  static fs::path out() { return dir_->path() / "one_thread"; }

  static TempDir* dir_;
  static std::string config_path_;
  static CampaignConfig* config_;
  static CampaignRunReport* report_;
  static std::vector<CampaignProgress> progress_calls_;
};

TempDir* CampaignRunTest::dir_ = nullptr;
std::string CampaignRunTest::config_path_;
CampaignConfig* CampaignRunTest::config_ = nullptr;
CampaignRunReport* CampaignRunTest::report_ = nullptr;
std::vector<CampaignProgress> CampaignRunTest::progress_calls_;

// `riskplan replay CAMPAIGN --episode K --variant V` drives exactly the run the campaign
// made: its metrics.json holds the campaign row's numbers. Unknown episodes or variants, and
// the oracle (which only runs inside a campaign), are bad input naming what exists.
TEST_F(CampaignRunTest, ReplayingACampaignEpisodeReproducesItsRow) {
  const CampaignEpisodeRow& row = report_->rows.at(2 * 3 + 0);  // episode 2, variant cvar
  ASSERT_EQ(row.variant, "cvar");
  ReplayCommandOptions options;
  options.scenario_path = config_path_;
  options.out_dir = (dir_->path() / "replayed").string();
  options.quiet = true;
  options.plots = false;
  options.campaign_episode = 2;
  options.campaign_variant = "cvar";
  std::ostringstream out, err;
  const int status = replayCommand(options, out, err);
  EXPECT_EQ(status, row.success ? 0 : 1) << err.str();
  const std::string metrics = readFile(fs::path(options.out_dir) / "metrics.json");
  auto number = [&metrics](const std::string& key) {
    const std::size_t at = metrics.find("\"" + key + "\": ");
    return at == std::string::npos ? std::nan("") : std::stod(metrics.substr(at + key.size() + 4));
  };
  EXPECT_NEAR(number("max_true_hazard"), row.max_true_hazard, 1e-9 * (1.0 + row.max_true_hazard));
  EXPECT_NEAR(number("path_length_m"), row.path_length_m, 1e-9 * (1.0 + row.path_length_m));

  struct Bad {
    int episode;
    const char* variant;
    const char* message;
  };
  for (const Bad& bad : {Bad{4, "cvar", "outside [0, 3]"}, Bad{0, "nope", "variants: cvar, bitstar, oracle"},
                         Bad{0, "oracle", "only inside a campaign"}}) {
    options.out_dir = (dir_->path() / ("bad_" + std::string(bad.variant))).string();
    options.campaign_episode = bad.episode;
    options.campaign_variant = bad.variant;
    std::ostringstream bad_out, bad_err;
    EXPECT_EQ(replayCommand(options, bad_out, bad_err), 2) << bad.variant;
    EXPECT_NE(bad_err.str().find(bad.message), std::string::npos) << bad_err.str();
  }
}

TEST_F(CampaignRunTest, FourEpisodeCampaignRunsEndToEnd) {
  const CampaignRunReport& r = *report_;
  EXPECT_EQ(r.total, 12);  // 4 episodes × 3 variants
  EXPECT_EQ(r.run, 12);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(r.errors, 0);
  ASSERT_EQ(r.rows.size(), 12u);
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const CampaignEpisodeRow& row = r.rows[i];
    EXPECT_EQ(row.episode, static_cast<int>(i / 3));  // sorted by (episode, variant)
    EXPECT_EQ(row.variant, config_->variants[i % 3].name);
    EXPECT_TRUE(row.error.empty()) << row.error;
    EXPECT_GT(row.steps, 0);
    EXPECT_GT(row.path_length_m, 0.0);
    EXPECT_EQ(row.success, row.goal_reached && row.collision_free && !row.exceeded_alpha);
    EXPECT_EQ(row.exceeded_alpha, row.max_true_hazard > 30.0);
  }
  // Every variant of an episode drove the same drawn scenario.
  for (std::size_t i = 0; i < r.rows.size(); i += 3) {
    for (std::size_t k = 1; k < 3; ++k) {
      EXPECT_EQ(r.rows[i + k].seed, r.rows[i].seed);
      EXPECT_EQ(r.rows[i + k].start, r.rows[i].start);
      EXPECT_EQ(r.rows[i + k].goal, r.rows[i].goal);
    }
  }
  // The oracle: one plan, never a replan, ratio 1 to itself; the others' ratios are their
  // lengths over the oracle's.
  for (std::size_t i = 0; i < r.rows.size(); i += 3) {
    const CampaignEpisodeRow& oracle = r.rows[i + 2];
    EXPECT_EQ(oracle.planner, "oracle");
    EXPECT_EQ(oracle.replans, 0);
    if (!oracle.goal_reached) continue;
    EXPECT_NEAR(oracle.path_length_ratio, 1.0, kTolerance);
    for (std::size_t k = 0; k < 2; ++k) {
      const CampaignEpisodeRow& row = r.rows[i + k];
      if (!row.goal_reached) continue;
      EXPECT_NEAR(row.path_length_ratio, row.path_length_m / oracle.path_length_m, kTolerance);
    }
  }

  // Files: rows as returned, the steps of every run, summaries with one line per variant.
  const std::vector<std::string> episode_lines = lines(readFile(out() / "episodes.csv"));
  ASSERT_EQ(episode_lines.size(), 13u);
  EXPECT_EQ(episode_lines.front(), campaignEpisodeHeader());
  for (std::size_t i = 0; i < r.rows.size(); ++i) EXPECT_EQ(episode_lines[i + 1], toCsv(r.rows[i]));
  std::map<std::pair<int, std::string>, int> steps_per_run;
  const std::vector<std::string> step_lines = lines(readFile(out() / "steps.csv"));
  ASSERT_FALSE(step_lines.empty());
  EXPECT_EQ(step_lines.front(), campaignStepHeader());
  for (std::size_t i = 1; i < step_lines.size(); ++i) {
    const CampaignStepRow step = parseStepRow(step_lines[i]);
    ++steps_per_run[{step.episode, step.variant}];
    // Every step names the supervisor's decision; a followed plan carries its span's risk.
    static const std::set<std::string> kStatuses = {"accepted", "repaired",   "stopped",
                                                    "holding",  "retreating", "exploring",
                                                    "infeasible", "goal"};
    EXPECT_EQ(kStatuses.count(step.status), 1u) << step_lines[i];
    if (step.status == "stopped" || step.status == "holding" || step.status == "retreating") {
      EXPECT_EQ(step.executed_plan_risk, 0.0) << step_lines[i];
    }
  }
  for (const CampaignEpisodeRow& row : r.rows) {
    const int recorded = steps_per_run[std::make_pair(row.episode, row.variant)];
    EXPECT_EQ(recorded, row.steps + 1) << row.variant;
    // Only the infeasible verdict comes with a reason, and it always does.
    EXPECT_EQ(row.verdict == "infeasible", !row.verdict_reason.empty())
        << row.variant << " " << row.episode << ": " << row.verdict << " / " << row.verdict_reason;
  }
  EXPECT_EQ(lines(readFile(out() / "summary.csv")).size(), 4u);
  const std::string md = readFile(out() / "summary.md");
  for (const CampaignVariant& v : config_->variants) {
    EXPECT_NE(md.find("| " + v.name + " |"), std::string::npos) << v.name;
  }
  EXPECT_TRUE(fs::is_regular_file(out() / "campaign.json"));

  // The summary agrees with the rows it was made from.
  ASSERT_EQ(r.summary.size(), 3u);
  for (const VariantSummary& s : r.summary) {
    int success = 0, exceeded = 0;
    double max_hazard_sum = 0.0;
    for (const CampaignEpisodeRow& row : r.rows) {
      if (row.variant != s.variant) continue;
      success += row.success;
      exceeded += row.exceeded_alpha;
      max_hazard_sum += row.max_true_hazard;
    }
    EXPECT_EQ(s.episodes, 4);
    EXPECT_NEAR(s.success_rate, success / 4.0, kTolerance);
    EXPECT_NEAR(s.exceed_alpha_rate, exceeded / 4.0, kTolerance);
    EXPECT_NEAR(s.max_hazard_mean, max_hazard_sum / 4.0, 1e-9);
  }

  // Progress: an initial report, then one per run, counting up to the total.
  ASSERT_EQ(progress_calls_.size(), 13u);
  EXPECT_EQ(progress_calls_.front().episode, -1);
  for (std::size_t i = 1; i < progress_calls_.size(); ++i) {
    EXPECT_EQ(progress_calls_[i].done, static_cast<int>(i));
    EXPECT_EQ(progress_calls_[i].total, 12);
    EXPECT_GE(progress_calls_[i].eta_s, 0.0);
  }
}

TEST_F(CampaignRunTest, ResumedCampaignRunsOnlyMissingRunsAndGivesTheSameRows) {
  TempDir resumed("resumed");
  fs::copy(out(), resumed.path(),
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  // An interrupted campaign: the last two rows missing, a third cut off mid-line, and the
  // steps of a run whose row was never written.
  const std::vector<std::string> all = lines(readFile(out() / "episodes.csv"));
  std::string truncated;
  for (std::size_t i = 0; i + 3 < all.size(); ++i) truncated += all[i] + "\n";
  truncated += all[all.size() - 3].substr(0, 25);
  resumed.write("episodes.csv", truncated);

  CampaignRunOptions options;
  options.out_dir = resumed.path().string();
  options.threads = 2;
  int runs = 0;
  options.progress = [&](const CampaignProgress& p) { runs += p.episode >= 0; };
  const CampaignRunReport report = runCampaign(*config_, options);
  EXPECT_EQ(report.skipped, 9);
  EXPECT_EQ(report.run, 3);
  EXPECT_EQ(runs, 3);
  EXPECT_EQ(report.threads, 2);
  EXPECT_EQ(report.threads_requested, 2);
  // summary.md says which plan times this session measured.
  EXPECT_NE(readFile(resumed.path() / "summary.md")
                .find("2 worker thread(s) on this machine for the 3 run(s) of this session; the 9 "
                      "resumed run(s) were timed in the session that ran them"),
            std::string::npos);
  EXPECT_EQ(deterministicColumns(resumed.path() / "episodes.csv"),
            deterministicColumns(out() / "episodes.csv"));
  EXPECT_EQ(deterministicColumns(resumed.path() / "steps.csv"),
            deterministicColumns(out() / "steps.csv"));

  // Complete now: nothing left to run.
  const CampaignRunReport again = runCampaign(*config_, options);
  EXPECT_EQ(again.skipped, 12);
  EXPECT_EQ(again.run, 0);
  EXPECT_EQ(runs, 3);
}

TEST_F(CampaignRunTest, SameSeedsGiveTheSameRowsWithOneAndTwoThreads) {
  TempDir two("two_threads");
  CampaignRunOptions options;
  options.out_dir = two.path().string();
  options.threads = 2;
  const CampaignRunReport report = runCampaign(*config_, options);
  EXPECT_EQ(report.threads, 2);
  EXPECT_EQ(report.run, 12);
  const std::vector<std::string> one_rows = deterministicColumns(out() / "episodes.csv");
  EXPECT_EQ(deterministicColumns(two.path() / "episodes.csv"), one_rows);
  EXPECT_EQ(deterministicColumns(two.path() / "steps.csv"),
            deterministicColumns(out() / "steps.csv"));
  // Not a tautology: the comparison sees the values (another seed gives other rows).
  ASSERT_EQ(one_rows.size(), 13u);
  EXPECT_NE(one_rows[1].find(std::to_string(report.rows[0].seed)), std::string::npos);
}

TEST_F(CampaignRunTest, DirectoryOfAnotherCampaignIsRefusedUnlessForced) {
  TempDir other("other");
  fs::copy(out(), other.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const fs::path changed = dir_->write("campaign_seed9.yaml", campaignText(1, 9));
  const CampaignConfig config = loadCampaign(changed.string());
  CampaignRunOptions options;
  options.out_dir = other.path().string();
  options.threads = 1;
  EXPECT_THROW(runCampaign(config, options), CampaignDirectoryError);
  options.force = true;
  const CampaignRunReport report = runCampaign(config, options);
  EXPECT_EQ(report.skipped, 0);
  EXPECT_EQ(report.run, 3);
  EXPECT_EQ(lines(readFile(other.path() / "episodes.csv")).size(), 4u);
}

TEST_F(CampaignRunTest, MoreEpisodesOfTheSameCampaignResumeTheEarlierOnes) {
  // The episode count is not part of the family: episode i is the same for any count.
  CampaignConfig fewer = *config_;
  fewer.episodes = 2;
  TempDir grow("grow");
  CampaignRunOptions options;
  options.out_dir = grow.path().string();
  options.threads = 1;
  EXPECT_EQ(runCampaign(fewer, options).run, 6);
  CampaignConfig more = *config_;
  more.episodes = 3;
  const CampaignRunReport report = runCampaign(more, options);
  EXPECT_EQ(report.skipped, 6);
  EXPECT_EQ(report.run, 3);
  const std::vector<std::string> grown = deterministicColumns(grow.path() / "episodes.csv");
  const std::vector<std::string> full = deterministicColumns(out() / "episodes.csv");
  ASSERT_EQ(grown.size(), 10u);
  EXPECT_TRUE(std::equal(grown.begin(), grown.end(), full.begin()));
}

// ---- episodes ----

class CampaignFiles : public ::testing::Test {
 protected:
  CampaignFiles() : dir_("files") { dir_.write("base.yaml", kBaseScenario); }
  fs::path write(const std::string& name, const std::string& text) {
    return dir_.write(name, text);
  }
  TempDir dir_;
};

TEST_F(CampaignFiles, EpisodeIsAPureFunctionOfSeedAndIndexAndHonoursTheRules) {
  const CampaignConfig config = loadCampaign(write("c.yaml", campaignText(20, 5)).string());
  std::set<std::uint64_t> seeds;
  for (int e = 0; e < config.episodes; ++e) {
    const Scenario a = episodeScenario(config, e);
    const Scenario b = episodeScenario(config, e);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.start.position, b.start.position);
    EXPECT_EQ(a.goal.position, b.goal.position);
    ASSERT_EQ(a.hazard_sources.size(), b.hazard_sources.size());
    for (std::size_t k = 0; k < a.hazard_sources.size(); ++k) {
      EXPECT_EQ(a.hazard_sources[k].centre, b.hazard_sources[k].centre);
      EXPECT_EQ(a.hazard_sources[k].gain, b.hazard_sources[k].gain);
    }
    seeds.insert(a.seed);

    const Eigen::Vector2d s = a.start.position, g = a.goal.position;
    EXPECT_TRUE(s.x() >= 0.5 && s.x() <= 1.5 && s.y() >= 0.5 && s.y() <= 3.0) << s.transpose();
    EXPECT_TRUE(g.x() >= 6.5 && g.x() <= 7.5 && g.y() >= 4.5 && g.y() <= 7.5) << g.transpose();
    EXPECT_GE((g - s).norm(), 5.0);
    ASSERT_GE(a.hazard_sources.size(), 1u);
    ASSERT_LE(a.hazard_sources.size(), 2u);
    const HazardField field(a.hazard_sources);
    EXPECT_LE(field.value(s), 15.0);  // default: α/2
    EXPECT_LE(field.value(g), 15.0);
    double nearest = 1e9;
    for (const HazardSource& source : a.hazard_sources) {
      EXPECT_GE(source.gain, 60.0);
      EXPECT_LE(source.gain, 120.0);
      EXPECT_TRUE(source.centre.x() >= 3.0 && source.centre.x() <= 5.0);
      const Eigen::Vector2d d = g - s;
      const double t = std::clamp((source.peak() - s).dot(d) / d.squaredNorm(), 0.0, 1.0);
      nearest = std::min(nearest, (source.peak() - (s + t * d)).norm());
    }
    EXPECT_LE(nearest, 1.0);
  }
  EXPECT_EQ(seeds.size(), static_cast<std::size_t>(config.episodes));  // distinct episodes

  // Another base seed draws other episodes.
  const CampaignConfig other = loadCampaign(write("d.yaml", campaignText(20, 6)).string());
  EXPECT_NE(episodeScenario(other, 0).start.position, episodeScenario(config, 0).start.position);
}

TEST_F(CampaignFiles, UnsatisfiableRulesAreAnErrorNamingTheReason) {
  std::string text = campaignText(2, 1);
  text.replace(text.find("min_distance: 5"), 15, "min_distance: 50");
  const CampaignConfig config = loadCampaign(write("c.yaml", text).string());
  try {
    episodeScenario(config, 0);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("min_distance"), std::string::npos) << e.what();
  }
}

TEST_F(CampaignFiles, VariantScenarioAppliesOverrides) {
  std::string text = campaignText(1, 1);
  text +=
      "  - name: neutral_conservative\n"
      "    risk: {metric: expectation, gradient: conservative, beta: 0.1}\n"
      "  - name: unaware\n"
      "    risk: {enabled: false}\n";
  const CampaignConfig config = loadCampaign(write("c.yaml", text).string());
  const Scenario base = episodeScenario(config, 0);
  const Scenario neutral = variantScenario(config, base, 3);
  EXPECT_EQ(neutral.planner.type, PlannerKind::kIgpmp2);  // the base scenario's type
  EXPECT_EQ(neutral.risk.cost.metric, RiskMetricKind::kExpectation);
  EXPECT_EQ(neutral.risk.cost.gradient_form, RiskGradientForm::kConservative);
  EXPECT_EQ(neutral.risk.cost.beta, 0.1);
  EXPECT_DOUBLE_EQ(neutral.planner.bitstar.trigger_beta, kDefaultTriggerBetaFraction * 0.1);  // follows the new beta
  EXPECT_FALSE(variantScenario(config, base, 4).risk.enabled);
  const Scenario bitstar = variantScenario(config, base, 1);
  EXPECT_EQ(bitstar.planner.type, PlannerKind::kBitStar);
  EXPECT_EQ(bitstar.planner.bitstar.max_iterations, 60);
  EXPECT_EQ(bitstar.start.position, base.start.position);
}

TEST(CampaignOracle, TruthGpReproducesTheHazard) {
  std::vector<HazardSource> sources(2);
  sources[0].centre = {5.0, 3.5};
  sources[0].gain = 100.0;
  sources[0].width_x = 1.1;
  sources[0].width_y = 0.9;
  sources[0].phase = 0.13;
  sources[1].centre = {3.0, 6.0};
  sources[1].gain = 70.0;
  sources[1].width_x = 0.8;
  sources[1].width_y = 1.2;
  sources[1].phase = 0.6;
  const HazardField field(sources);
  WorldBounds bounds;  // [0, 10]²
  const auto gp = truthGp(field, bounds, OracleSettings{});
  EXPECT_GT(gp->numSamples(), 50u);
  double worst = 0.0;
  for (double x = 0.013; x <= 10.0; x += 0.2) {
    for (double y = 0.007; y <= 10.0; y += 0.2) {
      const Eigen::Vector2d p(x, y);
      worst = std::max(worst, std::abs(gp->predict(p, false).mean - field.value(p)));
    }
  }
  EXPECT_LT(worst, kTruthTolerance);
  EXPECT_EQ(truthGp(HazardField{}, bounds, OracleSettings{})->numSamples(), 0u);
}

// ---- CSV and summaries ----

TEST(CampaignCsv, RowsRoundTripExactly) {
  CampaignEpisodeRow row;
  row.episode = 17;
  row.variant = "cvar_conservative";
  row.planner = "igpmp2";
  row.seed = 18446744073709551615ull;
  row.num_sources = 3;
  row.start = {0.1, 1.0 / 3.0};
  row.goal = {9.5, -2e-17};
  row.goal_reached = true;
  row.max_true_hazard = 31.387461651115256;
  row.path_length_m = 12.687885018795805;
  row.error = "solver said \"no\", twice";
  row.plan_time_p95_ms = 3.25;
  row.verdict = "infeasible";
  row.verdict_reason = "no path under alpha by the belief: known danger, or obstacles";
  const CampaignEpisodeRow back = parseEpisodeRow(toCsv(row));
  EXPECT_EQ(toCsv(back), toCsv(row));
  EXPECT_EQ(back.error, row.error);
  EXPECT_EQ(back.verdict, row.verdict);
  EXPECT_EQ(back.verdict_reason, row.verdict_reason);
  EXPECT_EQ(back.seed, row.seed);
  EXPECT_EQ(back.start.y(), row.start.y());
  EXPECT_TRUE(std::isnan(back.path_length_ratio));

  CampaignStepRow step;
  step.episode = 2;
  step.variant = "bitstar";
  step.step = 40;
  step.t_s = 10.000000000000002;
  step.num_samples = 41;
  step.triggered = true;
  step.status = "stopped";
  step.rejected_by = "risk_execution";
  step.executed_plan_risk = 29.5;
  step.planning_time_ms = 0.125;
  EXPECT_EQ(toCsv(parseStepRow(toCsv(step))), toCsv(step));
  EXPECT_EQ(parseStepRow(toCsv(step)).rejected_by, "risk_execution");
  EXPECT_THROW(parseEpisodeRow("1,2,3"), std::invalid_argument);
  EXPECT_THROW(parseStepRow(toCsv(step) + ",extra"), std::invalid_argument);
}

TEST_F(CampaignFiles, SummaryCountsRatesAgainstTheOracle) {
  const CampaignConfig config = loadCampaign(write("c.yaml", campaignText(2, 1)).string());
  auto row = [](int episode, const std::string& variant, double length, bool goal, bool free,
                double max_g) {
    CampaignEpisodeRow r;
    r.episode = episode;
    r.variant = variant;
    r.path_length_m = length;
    r.goal_reached = goal;
    r.collision_free = free;
    r.max_true_hazard = max_g;
    r.exceeded_alpha = max_g > 30.0;
    r.success = goal && free && !r.exceeded_alpha;
    r.replans = 10;
    return r;
  };
  std::vector<CampaignEpisodeRow> rows = {
      row(0, "cvar", 12.0, true, true, 20.0),
      row(0, "oracle", 10.0, true, true, 28.0),
      row(1, "cvar", 9.0, true, false, 40.0),
      row(1, "oracle", 8.0, true, true, 29.0),
      row(0, "bitstar", 11.0, false, true, 10.0),
      row(5, "cvar", 1.0, true, true, 0.0),  // episode beyond the campaign: left out
  };
  rows[1].verdict = "goal";
  rows[3].verdict = "infeasible";
  rows[4].verdict = "time_limit";
  rows[5].verdict = "infeasible";  // beyond the campaign: not counted
  CampaignEpisodeRow failed = row(1, "bitstar", 0.0, false, false, 0.0);
  failed.error = "could not run";
  rows.push_back(failed);
  std::vector<CampaignStepRow> steps(3);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    steps[i].variant = "cvar";
    steps[i].replanned = true;
    steps[i].planning_time_ms = 1.0 + static_cast<double>(i);
  }
  steps.push_back(steps.back());
  steps.back().replanned = false;  // not a planning call
  steps.back().planning_time_ms = 100.0;

  const std::vector<VariantSummary> summary = summarizeCampaign(config, rows, steps);
  ASSERT_EQ(summary.size(), 3u);
  const VariantSummary& cvar = summary[0];
  // 1 success in 2 runs, 1 exceedance in 2: Wilson [0.095, 0.905] for both.
  EXPECT_NEAR(cvar.success_interval.low, 0.0945, 1e-4);
  EXPECT_NEAR(cvar.success_interval.high, 0.9055, 1e-4);
  EXPECT_NEAR(cvar.exceed_alpha_interval.low, 0.0945, 1e-4);
  // Paired: episode 1 is the oracle's success and cvar's exceedance; bitstar ran episode 0 only.
  const std::string paired = pairedMarkdown(config, rows);
  EXPECT_NE(paired.find("| cvar | bitstar | 1 | 1 | 0 | 1.000 | 0 | 0 | 1.000 |"),
            std::string::npos)
      << paired;
  EXPECT_NE(paired.find("| cvar | oracle | 2 | 0 | 1 | 1.000 | 1 | 0 | 1.000 |"),
            std::string::npos)
      << paired;
  EXPECT_EQ(cvar.episodes, 2);
  EXPECT_NEAR(cvar.success_rate, 0.5, kTolerance);
  EXPECT_NEAR(cvar.collision_rate, 0.5, kTolerance);
  EXPECT_NEAR(cvar.exceed_alpha_rate, 0.5, kTolerance);
  EXPECT_NEAR(cvar.max_hazard_mean, 30.0, kTolerance);
  EXPECT_NEAR(cvar.max_hazard_p95, 20.0 + 0.95 * 20.0, kTolerance);  // numpy's linear rule
  EXPECT_EQ(cvar.ratio_episodes, 2);
  EXPECT_NEAR(cvar.length_ratio_mean, 0.5 * (12.0 / 10.0 + 9.0 / 8.0), kTolerance);
  EXPECT_NEAR(cvar.plan_time_median_ms, 2.0, kTolerance);
  EXPECT_NEAR(cvar.plan_time_p95_ms, 1.0 + 0.95 * 2.0, kTolerance);
  const VariantSummary& bitstar = summary[1];
  EXPECT_EQ(bitstar.episodes, 2);
  EXPECT_EQ(bitstar.errors, 1);
  EXPECT_NEAR(bitstar.success_rate, 0.0, kTolerance);
  EXPECT_NEAR(bitstar.collision_rate, 0.0, kTolerance);  // over the run that ran
  EXPECT_EQ(bitstar.ratio_episodes, 0);                  // goal not reached
  EXPECT_NEAR(bitstar.time_limit_rate, 0.5, kTolerance);  // of both runs, the failed one too
  EXPECT_NEAR(bitstar.infeasible_rate, 0.0, kTolerance);
  EXPECT_NEAR(summary[2].length_ratio_mean, 1.0, kTolerance);
  EXPECT_NEAR(summary[2].infeasible_rate, 0.5, kTolerance);
  EXPECT_NEAR(cvar.infeasible_rate, 0.0, kTolerance);
  EXPECT_NE(summaryMarkdown(config, summary).find("| infeasible | time limit |"), std::string::npos);
  EXPECT_TRUE(std::isnan(rows[4].path_length_ratio));
  EXPECT_NEAR(rows[0].path_length_ratio, 1.2, kTolerance);
}

TEST(CampaignStatistics, WilsonIntervalsAndTheExactMcNemarTest) {
  // Reference values of the 95 % Wilson score interval.
  EXPECT_NEAR(wilsonInterval(0, 20).low, 0.0, 1e-12);
  EXPECT_NEAR(wilsonInterval(0, 20).high, 0.1611, 1e-4);
  EXPECT_NEAR(wilsonInterval(3, 20).low, 0.0524, 1e-4);
  EXPECT_NEAR(wilsonInterval(3, 20).high, 0.3604, 1e-4);
  EXPECT_NEAR(wilsonInterval(20, 20).high, 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(wilsonInterval(0, 0).low));
  // Exact sign test: 5 to 0 gives 2/32; 6 to 1 gives 2·8/128; a tie or no pairs gives 1.
  EXPECT_NEAR(mcnemarExactP(5, 0), 0.0625, 1e-12);
  EXPECT_NEAR(mcnemarExactP(1, 6), 0.125, 1e-12);
  EXPECT_NEAR(mcnemarExactP(3, 3), 1.0, 1e-12);
  EXPECT_NEAR(mcnemarExactP(0, 0), 1.0, 1e-12);
}

// ---- strict parsing ----

// Expects loadCampaign to fail with what() starting "<file>:<line>:" and naming key_path.
void expectError(const fs::path& file, int line, const std::string& key_path,
                 const std::string& fragment) {
  try {
    loadCampaign(file.string());
    ADD_FAILURE() << file << ": loaded, expected an error at line " << line;
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.location().line, line) << what;
    EXPECT_EQ(e.keyPath(), key_path) << what;
    EXPECT_EQ(what.rfind(file.string() + ":" + std::to_string(line) + ":", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST_F(CampaignFiles, MalformedFilesGiveFileLineAndKey) {
  const std::string good = campaignText(2, 1);
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  // Lines of campaignText: 1 name, 2 base_scenario, 3 episodes, 4 seed, 5 start, 6 position,
  // 7 goal, 8 position, 9 min_distance, 10 hazard, 11 sources, 12 centre, 13 gain, 14 width,
  // 15 near_line, 16 variants, 17 - cvar, 18 planner, 19 risk, 20 - bitstar, 21 planner,
  // 22 type, 23 bitstar, 24 - oracle, 25 planner.
  expectError(write("a.yaml", edit("seed: 1", "sede: 1")), 4, "sede", "did you mean 'seed'");
  expectError(write("b.yaml", edit("  gain: {min: 60", "  gain: {min: 160")), 13, "hazard.gain.max",
              "must be >= min");
  expectError(write("c.yaml", edit("episodes: 2", "episodes: 0")), 3, "episodes", "[1,");
  expectError(write("d.yaml", edit("max_iterations: 60, ", "")), 20,
              "variants[1].planner.bitstar.max_iterations", "reproducible");
  expectError(write("e.yaml", edit("metric: cvar}", "metric: cvar, beta: 2}")), 19,
              "variants[0].risk.beta", "(0, 1)");
  expectError(write("f.yaml", edit("- name: oracle", "- name: cvar")), 24, "variants[2].name",
              "duplicate variant name");
  expectError(write("g.yaml", edit("{min: [6.5, 4.5], max: [7.5, 7.5]}",
                                   "{min: [6.5, 4.5], max: [7.5, 9.5]}")),
              8, "goal.position", "outside the base scenario's world");
  expectError(write("h.yaml", edit("base_scenario: base.yaml", "base_scenario: nowhere.yaml")), 2,
              "base_scenario", "not found");
  expectError(write("i.yaml", edit("    planner: {type: oracle}",
                                   "    planner: {type: oracle}\n    risk: {metric: var}")),
              26, "variants[2].risk.metric", "does not apply to the oracle");
  expectError(write("i2.yaml", edit("    planner: {type: oracle}",
                                    "    planner: {type: oracle}\n    risk: {mode: cautious}")),
              26, "variants[2].risk.mode", "never cautious");
  expectError(write("i3.yaml", edit("    planner: {type: oracle}",
                                    "    planner: {type: oracle}\n    risk: {growth_forecast_floor: 0.5}")),
              26, "variants[2].risk.growth_forecast_floor", "no slope forecast");
  expectError(write("i4.yaml", edit("    planner: {type: oracle}",
                                    "    planner: {type: oracle}\n    risk: {stop_evidence: 0.5}")),
              26, "variants[2].risk.stop_evidence", "knows the truth everywhere");
  expectError(write("j.yaml", edit("  near_line: 1.0", "  near_line: '1.0'")), 15,
              "hazard.near_line", "expected a number");
  // Document level: a second document, and text that yaml-cpp 0.7's YAML::LoadAll read as
  // endless empty documents (it never returned on this file).
  expectError(write("k.yaml", good + "---\nname: again\n"), 26, "", "a second one starts here");
  expectError(write("l.yaml", "- name: stray\n\"quoted\",\n"), 2, "",
              "does not continue the document above");
}

TEST_F(CampaignFiles, BitStarOnACarIsRefused) {
  std::string car = kBaseScenario;
  car.replace(car.find("type: point"), 11, "type: car");
  write("base.yaml", car);
  expectError(write("c.yaml", campaignText(1, 1)), 22, "variants[1].planner.type",
              "point robot only");
}

// ---- command line ----

struct CliRun {
  int status = -1;
  std::string output;
};

CliRun runCli(const std::string& arguments) {
  const std::string command = std::string(RISKPLAN_CLI) + " " + arguments + " 2>&1";
  CliRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

TEST_F(CampaignFiles, CliRunsACampaignAndRefusesBadInputWithStatus2) {
  std::string one = campaignText(1, 1);
  one.erase(one.find("  - name: bitstar"));  // 1 episode × 1 variant (cvar)
  const fs::path good = write("one.yaml", one);
  const fs::path out = dir_.path() / "out";
  const CliRun ok =
      runCli("campaign " + good.string() + " --out " + out.string() + " --no-plots --threads 1");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("campaign tiny_campaign: 1/1 runs (100 %)"), std::string::npos)
      << ok.output;
  EXPECT_EQ(lines(readFile(out / "episodes.csv")).size(), 2u);
  // summary.md names the command that made it, options included.
  EXPECT_NE(readFile(out / "summary.md")
                .find("Made by `riskplan campaign " + good.string() + " --out " + out.string() +
                      " --threads 1`"),
            std::string::npos);
  const CliRun resumed =
      runCli("campaign " + good.string() + " --out " + out.string() + " --no-plots --quiet");
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(resumed.output, "");
  // Nothing left to run: the thread count printed is the one used, with the one asked for.
  const CliRun done = runCli("campaign " + good.string() + " --out " + out.string() +
                             " --no-plots --threads 2 --episodes 1");
  EXPECT_EQ(done.status, 0) << done.output;
  EXPECT_NE(done.output.find("on 1 thread(s) (2 requested, 0 run(s) to do), 1 resumed"),
            std::string::npos)
      << done.output;

  const fs::path bad = write("bad.yaml", one + "extra_key: 1\n");
  const CliRun refused = runCli("campaign " + bad.string() + " --out " + out.string());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.output.find(bad.string() + ":"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("extra_key: unknown key"), std::string::npos) << refused.output;

  // Another campaign's directory: refused without --force.
  const fs::path other = write("other.yaml", campaignText(1, 2));
  const CliRun mismatch =
      runCli("campaign " + other.string() + " --out " + out.string() + " --no-plots");
  EXPECT_EQ(mismatch.status, 2);
  EXPECT_NE(mismatch.output.find("different campaign"), std::string::npos) << mismatch.output;
  EXPECT_EQ(runCli("campaign " + good.string() + " --out " + out.string() + " --threads -1").status,
            2);
}

TEST_F(CampaignFiles, AnExportedEpisodeReplaysToTheSameMetricsAsTheCampaignEpisode) {
  const fs::path campaign = write("c.yaml", campaignText(2, 3));
  const fs::path exported = dir_.path() / "episode1.yaml";
  const CliRun exporting = runCli("campaign " + campaign.string() +
                                  " --export 1 --variant cvar > " + exported.string());
  ASSERT_EQ(exporting.status, 0) << exporting.output;
  const fs::path from_file = dir_.path() / "from_file", from_campaign = dir_.path() / "from_campaign";
  const CliRun a = runCli("replay " + exported.string() + " --out " + from_file.string() +
                          " --quiet --no-plots");
  const CliRun b = runCli("replay " + campaign.string() + " --episode 1 --variant cvar --out " +
                          from_campaign.string() + " --quiet --no-plots");
  ASSERT_NE(a.status, 2) << a.output;
  EXPECT_EQ(a.status, b.status) << a.output << b.output;
  EXPECT_EQ(readFile(from_file / "metrics.json"), readFile(from_campaign / "metrics.json"));
  // Bad requests: no such variant, the oracle, an episode out of range, --export with --out.
  EXPECT_EQ(runCli("campaign " + campaign.string() + " --export 1 --variant nope").status, 2);
  EXPECT_EQ(runCli("campaign " + campaign.string() + " --export 1 --variant oracle").status, 2);
  EXPECT_EQ(runCli("campaign " + campaign.string() + " --export 7 --variant cvar").status, 2);
  EXPECT_EQ(runCli("campaign " + campaign.string() + " --export 1 --variant cvar --out x").status,
            2);
}

}  // namespace
}  // namespace riskplan
