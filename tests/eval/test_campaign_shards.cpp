// Campaigns on a cluster (docs/campaigns.md#on-a-cluster): a 5-episode, 2-variant campaign
// run once whole and once as 3 shards (--shard 0/3, 1/3, 2/3) merged gives byte-identical
// files apart from the wall-clock columns and the command named in summary.md; a shard
// directory says it is shard K/N and partial, and resumes like a whole run; merging a missing,
// repeated, unfinished or foreign shard is refused with a message naming it; bad --shard
// values and a non-empty --out are refused with status 2.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "riskplan/eval/campaign.h"
#include "csv_test_utils.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;

// The point-robot family of test_campaign.cpp (8 m × 8 m, 12 support states), with the
// cheapest pair of variants that still exercises the oracle's length ratio: a whole run of
// its 5 episodes takes about a second.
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

constexpr int kEpisodes = 5;
constexpr int kShards = 3;

std::string campaignText(int seed) {
  return "name: tiny_shards\n"
         "base_scenario: base.yaml\n"
         "episodes: " + std::to_string(kEpisodes) + "\n"
         "seed: " + std::to_string(seed) + "\n"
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
         "  - name: oracle\n"
         "    planner: {type: oracle}\n";
}

using test_csv::lines;
using test_csv::readFile;
using test_csv::splitComma;

// The CSV text with the fields of the given columns emptied, all else byte for byte.
std::string withoutColumns(const fs::path& csv, const std::vector<std::string>& columns) {
  const std::vector<std::string> all = lines(readFile(csv));
  if (all.empty()) return "";
  const std::vector<std::string> header = splitComma(all.front());
  std::string out;
  for (const std::string& line : all) {
    const std::vector<std::string> fields = splitComma(line);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const bool drop = i < header.size() && std::find(columns.begin(), columns.end(),
                                                       header[i]) != columns.end() &&
                        &line != &all.front();
      out += (i ? "," : "") + (drop ? std::string() : fields[i]);
    }
    out += "\n";
  }
  return out;
}

// What merge throws for options, or "" when it does not.
std::string mergeError(const CampaignMergeOptions& options) {
  try {
    mergeCampaignShards(options);
  } catch (const CampaignDirectoryError& e) {
    return e.what();
  }
  return "";
}

class CampaignShards : public ::testing::Test {
 protected:
  // One whole run and three shards of the same campaign, shared by the tests.
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("riskplan_test_shards_" + std::to_string(static_cast<long>(::getpid()))));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "base.yaml") << kBaseScenario;
    std::ofstream(*dir_ / "campaign.yaml") << campaignText(5);
    config_ = new CampaignConfig(loadCampaign((*dir_ / "campaign.yaml").string()));
    CampaignRunOptions whole;
    whole.out_dir = (*dir_ / "whole").string();
    whole.threads = 2;
    runCampaign(*config_, whole);
    for (int k = 0; k < kShards; ++k) {
      CampaignRunOptions shard;
      shard.out_dir = shardDir(k).string();
      shard.threads = 1;
      shard.shard = {k, kShards};
      shard_reports_.push_back(runCampaign(*config_, shard));
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete config_;
    delete dir_;
  }
  static fs::path shardDir(int k) { return *dir_ / ("shard-" + std::to_string(k)); }
  static CampaignMergeOptions mergeOf(const std::vector<fs::path>& inputs, const fs::path& out) {
    CampaignMergeOptions options;
    for (const fs::path& input : inputs) options.inputs.push_back(input.string());
    options.out_dir = out.string();
    return options;
  }

  static fs::path* dir_;
  static CampaignConfig* config_;
  static std::vector<CampaignRunReport> shard_reports_;
};

fs::path* CampaignShards::dir_ = nullptr;
CampaignConfig* CampaignShards::config_ = nullptr;
std::vector<CampaignRunReport> CampaignShards::shard_reports_;

TEST_F(CampaignShards, MergedShardsWriteWhatOneWholeRunWrites) {
  const fs::path merged = *dir_ / "merged";
  const CampaignMergeReport report =
      mergeCampaignShards(mergeOf({shardDir(2), shardDir(0), shardDir(1)}, merged));
  EXPECT_EQ(report.total, kEpisodes * 2);
  EXPECT_EQ(report.rows.size(), static_cast<std::size_t>(kEpisodes * 2));
  const fs::path whole = *dir_ / "whole";
  for (const char* csv : {"episodes.csv", "steps.csv"}) {
    SCOPED_TRACE(csv);
    const std::string expected = withoutColumns(whole / csv, kCampaignTimingColumns);
    EXPECT_EQ(withoutColumns(merged / csv, kCampaignTimingColumns), expected);
    EXPECT_GT(lines(expected).size(), 2u);
  }
  // The ratios against the oracle are there (every episode of a shard holds both variants).
  EXPECT_NE(readFile(merged / "episodes.csv").find(",1,"), std::string::npos);
  EXPECT_EQ(readFile(merged / "campaign.json"), readFile(whole / "campaign.json"));
  EXPECT_EQ(readFile(merged / "campaign.yaml"), readFile(whole / "campaign.yaml"));
  const std::vector<std::string> summary_timing = {"plan_time_median_ms", "plan_time_p95_ms"};
  EXPECT_EQ(withoutColumns(merged / "summary.csv", summary_timing),
            withoutColumns(whole / "summary.csv", summary_timing));
  const std::string md = readFile(merged / "summary.md");
  EXPECT_NE(md.find("Made by `riskplan campaign merge " + shardDir(2).string()), std::string::npos)
      << md;
  EXPECT_EQ(md.find("Partial"), std::string::npos);
  // The paired comparison depends on rows only: identical.
  const std::string whole_md = readFile(whole / "summary.md");
  EXPECT_EQ(md.substr(md.find("## Paired")), whole_md.substr(whole_md.find("## Paired")));
}

TEST_F(CampaignShards, AShardRunsEveryNthEpisodeSaysSoAndResumes) {
  // Shard 1 of 3 of 5 episodes: episodes 1 and 4.
  EXPECT_EQ(shard_reports_[1].total, 2 * 2);
  std::vector<int> episodes;
  for (const CampaignEpisodeRow& row : shard_reports_[1].rows) episodes.push_back(row.episode);
  EXPECT_EQ(episodes, (std::vector<int>{1, 1, 4, 4}));
  EXPECT_NE(readFile(shardDir(1) / "campaign.json").find("\"shard\": \"1/3\""), std::string::npos);
  EXPECT_NE(readFile(shardDir(1) / "summary.md")
                .find("**Partial: shard 1/3** of the campaign, the episodes i with i mod 3 = 1 "
                      "(2 of 5)"),
            std::string::npos);

  CampaignRunOptions again;
  again.out_dir = shardDir(1).string();
  again.threads = 1;
  again.shard = {1, kShards};
  const CampaignRunReport resumed = runCampaign(*config_, again);
  EXPECT_EQ(resumed.run, 0);
  EXPECT_EQ(resumed.skipped, 4);

  // Another shard, or the whole campaign, in a shard's directory would mix the two.
  again.shard = {2, kShards};
  try {
    runCampaign(*config_, again);
    ADD_FAILURE() << "shard 2/3 ran in the directory of shard 1/3";
  } catch (const CampaignDirectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("holds shard 1/3 of this campaign, not shard 2/3"),
              std::string::npos)
        << e.what();
  }
  again.shard = {};
  EXPECT_THROW(runCampaign(*config_, again), CampaignDirectoryError);

  // An interrupted shard (its last run lost) runs that run again, and only that one.
  const fs::path cut = *dir_ / "cut-shard-2";
  fs::remove_all(cut);
  fs::copy(shardDir(2), cut, fs::copy_options::recursive);
  std::vector<std::string> rows = lines(readFile(cut / "episodes.csv"));
  rows.pop_back();
  std::string text;
  for (const std::string& row : rows) text += row + "\n";
  std::ofstream(cut / "episodes.csv", std::ios::trunc) << text;
  again.out_dir = cut.string();
  again.shard = {2, kShards};
  EXPECT_EQ(runCampaign(*config_, again).run, 1);
  EXPECT_EQ(withoutColumns(cut / "episodes.csv", kCampaignTimingColumns),
            withoutColumns(shardDir(2) / "episodes.csv", kCampaignTimingColumns));
}

TEST_F(CampaignShards, MergeNamesMissingRepeatedUnfinishedAndForeignShards) {
  const fs::path out = *dir_ / "refused";
  // A shard left out: the episodes and the shard are named.
  std::string error = mergeError(mergeOf({shardDir(0), shardDir(2)}, out));
  EXPECT_NE(error.find("leave episodes 1, 4 of 5 out; missing: shard 1/3"), std::string::npos)
      << error;
  // The same shard twice, once as a copy.
  const fs::path copy = *dir_ / "copy-of-shard-0";
  fs::remove_all(copy);
  fs::copy(shardDir(0), copy, fs::copy_options::recursive);
  error = mergeError(mergeOf({shardDir(0), shardDir(1), shardDir(2), copy}, out));
  EXPECT_NE(error.find("both hold episodes 0, 3"), std::string::npos) << error;
  error = mergeError(mergeOf({shardDir(0), shardDir(1), shardDir(0)}, out));
  EXPECT_NE(error.find("is given twice"), std::string::npos) << error;
  // An unfinished shard (its last run cut off): the run is named, and how to resume.
  {
    std::vector<std::string> rows = lines(readFile(copy / "episodes.csv"));
    rows.pop_back();
    std::string text;
    for (const std::string& row : rows) text += row + "\n";
    std::ofstream(copy / "episodes.csv", std::ios::trunc) << text;
  }
  error = mergeError(mergeOf({copy, shardDir(1), shardDir(2)}, out));
  EXPECT_NE(error.find("(shard 0/3) is unfinished: 1 run(s) missing (episode 3: oracle)"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("--shard 0/3"), std::string::npos) << error;
  // A shard of another campaign (another seed, so other episodes).
  std::ofstream(*dir_ / "other.yaml") << campaignText(9);
  CampaignRunOptions other;
  other.out_dir = (*dir_ / "other-shard-2").string();
  other.threads = 1;
  other.shard = {2, kShards};
  runCampaign(loadCampaign((*dir_ / "other.yaml").string()), other);
  error = mergeError(mergeOf({shardDir(0), shardDir(1), other.out_dir}, out));
  EXPECT_NE(error.find("are not runs of the same campaign: the episode rules, seed"),
            std::string::npos)
      << error;
  // Not a campaign directory at all.
  error = mergeError(mergeOf({shardDir(0), *dir_}, out));
  EXPECT_NE(error.find("is not a campaign directory (no campaign.json)"), std::string::npos)
      << error;
  EXPECT_FALSE(fs::exists(out / "episodes.csv"));
}

TEST_F(CampaignShards, MergeNeverWritesIntoANonEmptyDirectoryWithoutForce) {
  const fs::path out = *dir_ / "taken";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "mine";
  CampaignMergeOptions options = mergeOf({shardDir(0), shardDir(1), shardDir(2)}, out);
  EXPECT_NE(mergeError(options).find("is not empty; use another --out directory, or --force"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out / "episodes.csv"));
  options.force = true;
  mergeCampaignShards(options);
  EXPECT_TRUE(fs::exists(out / "episodes.csv"));
  EXPECT_EQ(readFile(out / "notes.txt"), "mine");  // --force replaces riskplan's files only
  // Into one of its own inputs: refused even with --force.
  options.out_dir = shardDir(1).string();
  EXPECT_NE(mergeError(options).find("is one of the inputs"), std::string::npos);
}

TEST_F(CampaignShards, TheCommandsRefuseBadShardsAndBadMergesWithStatus2) {
  CampaignCommandOptions run;
  run.config_path = (*dir_ / "campaign.yaml").string();
  run.out_dir = (*dir_ / "bad-shard").string();
  run.plots = false;
  run.quiet = true;
  for (const char* shard : {"3/3", "0/0", "1", "a/3", "-1/3", "1/3/3", ""}) {
    SCOPED_TRACE(shard);
    run.shard = shard;
    std::ostringstream out, err;
    EXPECT_EQ(campaignCommand(run, out, err), 2);
    const std::string message = err.str();
    EXPECT_NE(message.find("--shard"), std::string::npos) << message;
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "bad-shard" / "episodes.csv"));

  CampaignMergeCommandOptions merge;
  merge.inputs = {shardDir(0).string(), shardDir(1).string()};
  merge.out_dir = (*dir_ / "merge-cli").string();
  merge.plots = false;
  std::ostringstream out, err;
  EXPECT_EQ(campaignMergeCommand(merge, out, err), 2);
  EXPECT_NE(err.str().find("riskplan campaign merge: the inputs leave episodes 2 of 5 out; "
                           "missing: shard 2/3"),
            std::string::npos)
      << err.str();
  merge.inputs.push_back(shardDir(2).string());
  merge.quiet = true;
  std::ostringstream out2, err2;
  EXPECT_EQ(campaignMergeCommand(merge, out2, err2), 0) << err2.str();
  EXPECT_TRUE(fs::exists(*dir_ / "merge-cli" / "summary.md"));
}

}  // namespace
}  // namespace riskplan
