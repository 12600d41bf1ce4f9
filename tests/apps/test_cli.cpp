// The riskplan command line as a user meets it: every malformed scenario gives one clear
// message naming file, line and key, and exit status 2; outputs are never overwritten without
// --force; two replays with the same seed write identical metrics.json.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Every run is memory-capped (ASan's RSS limit in the sanitizer build, which cannot run
// under ulimit -v), so a scenario that slips past the size limits fails the test instead of
// swapping. ASan's RSS also counts the freed memory it quarantines to catch use after free:
// at its default size the BIT* episode below held 2.39 GB against 26 MB in the Release build
// (1.05 GB with a 64 MB quarantine, 0.43 GB with 16 MB), so the quarantine is capped at 64 MB
// for the cap to measure the program, not the sanitizer.
std::string memoryCap() {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) {
    const char* options = std::getenv("ASAN_OPTIONS");
    return "ASAN_OPTIONS='" + std::string(options ? options : "") +
           ":quarantine_size_mb=64:hard_rss_limit_mb=2000' ";
  }
  return "ulimit -v 2048000; ";
}

CliRun run(const std::string& arguments, const std::string& environment = "") {
  const std::string command =
      memoryCap() + environment + std::string(RISKPLAN_CLI) + " " + arguments + " 2>&1";
  CliRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A path no other process uses (ctest runs tests in parallel, and other checkouts may run the
// same suite at the same time), which does not exist yet.
fs::path freshDirectory(const std::string& name) {
  std::string pattern = (fs::temp_directory_path() / ("riskplan_cli_" + name + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
  fs::remove_all(pattern);
  return pattern;
}

const fs::path kSource(RISKPLAN_SOURCE_DIR);
const std::string kScenario = (kSource / "data" / "scenarios" / "source_on_line.yaml").string();

TEST(Cli, EveryMalformedScenarioGivesOneLineNamingFileLineAndKeyAndStatus2) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests" / "data" / "scenarios_bad")) {
    if (entry.path().extension() != ".yaml") continue;
    // First line of each corpus file: "# expect: <line> <key|-> <fragment…>".
    std::ifstream in(entry.path());
    std::string header;
    std::getline(in, header);
    std::istringstream fields(header.substr(header.find(':') + 1));
    std::string line, key;
    fields >> line >> key;
    SCOPED_TRACE(entry.path().filename().string());
    const CliRun validate = run("validate '" + entry.path().string() + "'");
    EXPECT_EQ(validate.status, 2) << validate.output;
    EXPECT_EQ(std::count(validate.output.begin(), validate.output.end(), '\n'), 1) << validate.output;
    EXPECT_NE(validate.output.find(entry.path().filename().string()), std::string::npos);
    if (line != "-") {
      EXPECT_NE(validate.output.find(":" + line + ":"), std::string::npos) << validate.output;
    }
    if (key != "-") {
      EXPECT_NE(validate.output.find(key), std::string::npos) << validate.output;
    }

    const fs::path out = freshDirectory("bad");
    const CliRun replay = run("replay '" + entry.path().string() + "' --out '" + out.string() + "' --no-plots");
    EXPECT_EQ(replay.status, 2) << replay.output;
    EXPECT_EQ(replay.output, validate.output);
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for a bad scenario";
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(Cli, ValidateAcceptsEveryShippedScenario) {
  for (const auto& entry : fs::directory_iterator(kSource / "data" / "scenarios")) {
    const CliRun r = run("validate '" + entry.path().string() + "'");
    EXPECT_EQ(r.status, 0) << entry.path() << ": " << r.output;
  }
}

TEST(Cli, UsageErrorsExitWith2) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("replay").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("replay '" + kScenario + "'").status, 2) << "--out is required";
  EXPECT_EQ(run("--version").status, 0);
}

TEST(Cli, ValidateExplainSaysWhereEachPeakIsAndWhatUnexploredSpaceIsWorth) {
  const std::string car = (kSource / "data" / "scenarios" / "experiment2_car.yaml").string();
  const CliRun explained = run("validate --explain '" + car + "'");
  EXPECT_EQ(explained.status, 0) << explained.output;
  // The source's centre is (5, 5.8); orbit_radius 1.5 at phase 0 puts the peak 1.5 m above.
  EXPECT_NE(explained.output.find("hazard.sources[0]: peak 100 at (5, 7.3) (centre (5, 5.8)"),
            std::string::npos)
      << explained.output;
  // CVaR at beta 0.2 of N(0, 45): 6.708 · 1.3998 = 9.39, under alpha = 10.
  EXPECT_NE(explained.output.find("(r_beta of N(0, 45)) 9.39, 0.61 under alpha"),
            std::string::npos)
      << explained.output;
  EXPECT_EQ(run("validate '" + car + "'").output.find("peak"), std::string::npos);
}

TEST(Cli, AMistypedSubcommandOrOptionIsNamedWithTheNearestValidOne) {
  const CliRun subcommand = run("repaly '" + kScenario + "' --out x");
  EXPECT_EQ(subcommand.status, 2);
  EXPECT_NE(subcommand.output.find("unknown subcommand 'repaly' (did you mean 'replay'?)"),
            std::string::npos)
      << subcommand.output;
  const CliRun option = run("replay '" + kScenario + "' --otu x");
  EXPECT_EQ(option.status, 2);
  EXPECT_NE(option.output.find("unknown option '--otu' (did you mean '--out'?)"),
            std::string::npos)
      << option.output;
  const CliRun far = run("campaign x --frobnicate");
  EXPECT_EQ(far.status, 2);
  EXPECT_NE(far.output.find("unknown option '--frobnicate'; run 'riskplan campaign --help'"),
            std::string::npos)
      << far.output;
  EXPECT_EQ(run("replay --help").status, 0);
}

TEST(Cli, ExistingOutputIsNotOverwrittenWithoutForce) {
  const fs::path out = freshDirectory("force");
  fs::create_directories(out);
  std::ofstream(out / "metrics.json") << "user data\n";
  std::ofstream(out / "notes.txt") << "keep me\n";

  const CliRun refused = run("replay '" + kScenario + "' --out '" + out.string() + "' --quiet --no-plots");
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.output.find("--force"), std::string::npos) << refused.output;
  EXPECT_EQ(readFile(out / "metrics.json"), "user data\n");

  const CliRun forced =
      run("replay '" + kScenario + "' --out '" + out.string() + "' --quiet --no-plots --force");
  EXPECT_EQ(forced.status, 0) << forced.output;
  EXPECT_NE(readFile(out / "metrics.json"), "user data\n");
  EXPECT_EQ(readFile(out / "notes.txt"), "keep me\n") << "--force touches only riskplan's files";
  fs::remove_all(out);
}

TEST(Cli, TwoReplaysWithTheSameSeedWriteIdenticalMetrics) {
  const fs::path a = freshDirectory("seed_a"), b = freshDirectory("seed_b");
  ASSERT_EQ(run("replay '" + kScenario + "' --out '" + a.string() + "' --quiet --no-plots").status, 0);
  ASSERT_EQ(run("replay '" + kScenario + "' --out '" + b.string() + "' --quiet --no-plots").status, 0);
  EXPECT_EQ(readFile(a / "metrics.json"), readFile(b / "metrics.json"));
  EXPECT_EQ(readFile(a / "executed.csv"), readFile(b / "executed.csv"));
  EXPECT_EQ(readFile(a / "samples.csv"), readFile(b / "samples.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// point_small's episode 14 with BIT*: near the goal its straight segment became the optimum,
// and OMPL 1.5's BIT* segfaulted on that trivial solution (the campaign died at run 88). It now
// runs to its verdict, with an exit status of 0 or 1 and a metrics.json, not a signal.
TEST(Cli, TheBitstarEpisodeThatCrashedOmplRunsToItsVerdict) {
  const fs::path out = freshDirectory("bitstar_ep14");
  const std::string campaign = (kSource / "data" / "campaigns" / "point_small.yaml").string();
  const CliRun r = run("replay '" + campaign + "' --episode 14 --variant bitstar --out '" +
                       out.string() + "' --quiet --no-plots");
  EXPECT_TRUE(r.status == 0 || r.status == 1) << "status " << r.status << ": " << r.output;
  EXPECT_TRUE(fs::exists(out / "metrics.json")) << r.output;
  fs::remove_all(out);
}

TEST(Cli, ReplayWritesTheRunDirectoryAndProgress) {
  const fs::path out = freshDirectory("full");
  const CliRun r = run("replay '" + kScenario + "' --out '" + out.string() + "' --no-plots");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("step  10 (planned 50)"), std::string::npos) << "progress lines";
  for (const char* file : {"metrics.json", "timing.json", "run.json", "executed.csv", "samples.csv",
                           "steps.csv", "triggers.csv", "fields/grid.json", "fields/true_hazard.csv",
                           "fields/sdf.csv", "fields/belief_step_0000.csv", "plans/plan_step_0000.csv",
                           "plans/plan_step_0049.csv"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const CliRun quiet = run("replay '" + kScenario + "' --out '" + out.string() + "' --no-plots --quiet --force");
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.output, "") << "--quiet silences progress";
  fs::remove_all(out);
}

TEST(Cli, FigureFormatAndColourRangeAreCheckedAndPassedToThePlotter) {
  const fs::path out = freshDirectory("figure_options");
  for (const auto& [arguments, fragment] : std::vector<std::pair<std::string, std::string>>{
           {"--figure-format tiff", "'tiff' is not a figure format"},
           {"--figure-format png,gif", "'gif' is not a figure format"},
           {"--color-range 40,10", "LO (40) must be less than HI (10)"},
           {"--color-range 5", "--color-range"}}) {
    const CliRun r = run("replay '" + kScenario + "' --out '" + out.string() + "' " + arguments);
    EXPECT_EQ(r.status, 2) << arguments << ": " << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << arguments << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << arguments << ": checked before the run";
  }
  // A stand-in plotter that records its arguments shows what replay passes on.
  const fs::path stub = freshDirectory("figure_options_stub");
  fs::create_directories(stub);
  {
    std::ofstream script(stub / "plot.py");
    script << "import os, sys\n"
              "os.makedirs(os.path.join(sys.argv[1], 'figures'), exist_ok=True)\n"
              "open(os.path.join(sys.argv[1], 'figures', 'args.txt'), 'w')"
              ".write(' '.join(sys.argv[2:]))\n";
  }
  const CliRun r = run("replay '" + kScenario + "' --out '" + out.string() +
                       "' --quiet --figure-format pdf,svg --color-range=-5,40",
                       "RISKPLAN_PLOT_SCRIPT='" + (stub / "plot.py").string() + "' ");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(readFile(out / "figures" / "args.txt"), "--format pdf,svg --color-range -5 40 --quiet");
  fs::remove_all(out);
  fs::remove_all(stub);
}

// --shard K/N and `campaign merge` (docs/campaigns.md#on-a-cluster): a bad shard is one line
// and status 2 before anything runs; merge's usage errors likewise.
TEST(Cli, BadShardsAndMergeUsageExitWith2) {
  const std::string campaign = (kSource / "data" / "campaigns" / "point_small.yaml").string();
  const fs::path out = freshDirectory("shard");
  for (const std::string shard : {"3/3", "0/0", "2", "x/3", "1/-3"}) {
    SCOPED_TRACE(shard);
    const CliRun r = run("campaign '" + campaign + "' --out '" + out.string() + "' --shard '" +
                         shard + "' --no-plots --quiet");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("riskplan campaign: --shard "), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  const CliRun k = run("campaign '" + campaign + "' --out '" + out.string() + "' --shard 3/3");
  EXPECT_NE(k.output.find("K must be in [0, 2] (shards count from 0, as SLURM_ARRAY_TASK_ID)"),
            std::string::npos)
      << k.output;
  EXPECT_FALSE(fs::exists(out / "episodes.csv"));

  EXPECT_EQ(run("campaign").status, 2);
  EXPECT_EQ(run("campaign merge --out '" + out.string() + "'").status, 2) << "no shards";
  EXPECT_EQ(run("campaign merge '" + out.string() + "'").status, 2) << "--out is required";
  const CliRun missing = run("campaign merge '" + (out / "nowhere").string() + "' --out '" +
                             out.string() + "' --no-plots");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("riskplan campaign merge: '" + (out / "nowhere").string() +
                                "' is not a directory"),
            std::string::npos)
      << missing.output;
  const CliRun typo = run("campaign merge a b --otu x");
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.output.find("campaign merge: unknown option '--otu' (did you mean '--out'?); "
                             "run 'riskplan campaign merge --help'"),
            std::string::npos)
      << typo.output;
  EXPECT_EQ(run("campaign merge --help").status, 0);
  fs::remove_all(out);
}

}  // namespace
