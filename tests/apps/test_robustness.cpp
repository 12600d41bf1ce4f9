// Bad input at its size and edges, as a hostile or careless user gives it: memory and time
// bombs that a form-only loader lets through, oversized and unreadable files, what --force
// may touch, interrupted runs and concurrent campaigns. Every riskplan started here runs
// under a memory cap (ulimit -v, or ASan's RSS limit in the sanitizer build, where ulimit -v
// cannot be used), so a regression fails instead of swapping. Large inputs are generated
// here, never committed.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;

const fs::path kSource(RISKPLAN_SOURCE_DIR);
const std::string kScenario = (kSource / "data" / "scenarios" / "source_on_line.yaml").string();
const std::string kCampaign = (kSource / "data" / "campaigns" / "point_small.yaml").string();
constexpr int kMemoryCapMb = 2000;

// The shell prefix that caps riskplan's memory.
std::string memoryCap() {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) {
    const char* options = std::getenv("ASAN_OPTIONS");
    return "ASAN_OPTIONS='" + std::string(options ? options : "") +
           ":hard_rss_limit_mb=" + std::to_string(kMemoryCapMb) + "' ";
  }
  return "ulimit -v " + std::to_string(kMemoryCapMb * 1024) + "; ";
}

struct CliRun {
  int status = -1;
  std::string output;  // stdout and stderr
  double seconds = 0.0;
};

CliRun run(const std::string& arguments) {
  const std::string command =
      memoryCap() + "timeout 120 " + std::string(RISKPLAN_CLI) + " " + arguments + " 2>&1";
  CliRun result;
  const auto started = std::chrono::steady_clock::now();
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path freshDirectory(const std::string& name) {
  std::string pattern =
      (fs::temp_directory_path() / ("riskplan_robust_" + name + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

const char* const kBase =
    "world: {min: [0, 0], max: [10, 10]}\nstart: {position: [1, 1]}\ngoal: {position: [9, 9]}\n";

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(SizeLimits, MemoryBombsAreRefusedByValidateAndReplayWithTheKey) {
  const fs::path dir = freshDirectory("bombs");
  const std::pair<const char*, const char*> cases[] = {
      {"duration: 1e12\n", "duration"},
      {"planner: {igpmp2: {interpolation_points: 1000000000}}\n",
       "planner.igpmp2.interpolation_points"},
      {"planner: {type: bitstar, bitstar: {samples_per_batch: 1000000000}}\n",
       "planner.bitstar.samples_per_batch"},
      {"planner: {igpmp2: {intervals: 100000}}\n", "planner.igpmp2.intervals"},
      {"duration: 5000\nsensor: {spacing: 1e-6}\n", "sensor.spacing"},
  };
  int index = 0;
  for (const auto& [text, key] : cases) {
    SCOPED_TRACE(text);
    const fs::path file = dir / ("bomb_" + std::to_string(index++) + ".yaml");
    std::ofstream(file) << kBase << text;
    const CliRun validate = run("validate '" + file.string() + "'");
    EXPECT_EQ(validate.status, 2) << validate.output;
    EXPECT_NE(validate.output.find(key), std::string::npos) << validate.output;
    EXPECT_EQ(lineCount(validate.output), 1) << validate.output;
    const CliRun replay = run("replay '" + file.string() + "' --out '" + (dir / "out").string() +
                              "' --quiet --no-plots");
    EXPECT_EQ(replay.status, 2) << replay.output;
    EXPECT_EQ(replay.output.find("bad_alloc"), std::string::npos) << replay.output;
  }
  fs::remove_all(dir);
}

TEST(SizeLimits, SlowButRunnableValuesValidateWithAWarning) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests" / "data" / "scenarios_slow")) {
    // First line: "# warn: <line> <key> <fragment…>".
    std::ifstream in(entry.path());
    std::string header;
    std::getline(in, header);
    std::istringstream fields(header.substr(header.find(':') + 1));
    std::string line, key, fragment;
    fields >> line >> key;
    std::getline(fields >> std::ws, fragment);
    SCOPED_TRACE(entry.path().filename().string());
    const CliRun validate = run("validate '" + entry.path().string() + "'");
    EXPECT_EQ(validate.status, 0) << validate.output;
    EXPECT_NE(validate.output.find(":" + line + ":"), std::string::npos) << validate.output;
    EXPECT_NE(validate.output.find(key + ": warning: "), std::string::npos) << validate.output;
    EXPECT_NE(validate.output.find(fragment), std::string::npos) << validate.output;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

TEST(SizeLimits, ShippedScenariosValidateWithoutSizeWarnings) {
  for (const auto& entry : fs::directory_iterator(kSource / "data" / "scenarios")) {
    const CliRun validate = run("validate '" + entry.path().string() + "'");
    EXPECT_EQ(validate.status, 0) << validate.output;
    // The only warning a shipped scenario carries is about its prior (the shipped priors trust
    // unexplored space, by design of the paper's experiments), never about its size.
    std::istringstream lines(validate.output);
    for (std::string line; std::getline(lines, line);) {
      if (line.find("warning") == std::string::npos) continue;
      EXPECT_NE(line.find("prior risk of unexplored space"), std::string::npos) << line;
    }
  }
}

TEST(PriorRisk, ValidateWarnsWhenUnexploredSpaceIsAboveAlpha) {
  const fs::path dir = freshDirectory("prior");
  const fs::path file = dir / "prior.yaml";
  std::string text = readFile(kSource / "data" / "scenarios" / "source_on_line.yaml");
  const std::string from = "signal_variance: 196";
  text.replace(text.find(from), from.size(), "signal_variance: 400");
  std::ofstream(file) << text;
  const CliRun validate = run("validate '" + file.string() + "'");
  EXPECT_EQ(validate.status, 0) << validate.output;
  EXPECT_NE(validate.output.find("gp.signal_variance: warning: the prior risk of unexplored space"),
            std::string::npos)
      << validate.output;
  EXPECT_NE(validate.output.find("may not move"), std::string::npos) << validate.output;
}

TEST(InputFiles, AFiftyMegabyteListIsRefusedUnparsed) {
  const fs::path dir = freshDirectory("biglist");
  const fs::path file = dir / "big.yaml";
  {
    std::ofstream out(file);
    out << kBase << "junk: [";
    const std::string chunk(1 << 20, ',');  // "1,1,1,…" in 1 MB pieces
    std::string ones;
    for (std::size_t i = 0; i < chunk.size() / 2; ++i) ones += "1,";
    for (int i = 0; i < 51; ++i) out << ones;
    out << "1]\n";
  }
  const CliRun validate = run("validate '" + file.string() + "'");
  EXPECT_EQ(validate.status, 2) << validate.output;
  EXPECT_NE(validate.output.find("at most 1048576"), std::string::npos) << validate.output;
  EXPECT_LT(validate.seconds, 10.0);

  std::ofstream(dir / "campaign.yaml") << readFile(file);
  const CliRun campaign = run("campaign '" + (dir / "campaign.yaml").string() + "' --out '" +
                              (dir / "out").string() + "' --quiet --no-plots");
  EXPECT_EQ(campaign.status, 2) << campaign.output;
  EXPECT_NE(campaign.output.find("at most 1048576"), std::string::npos) << campaign.output;
  fs::remove_all(dir);
}

TEST(InputFiles, FifoAndDevicesAreRefusedNotRead) {
  const fs::path dir = freshDirectory("fifo");
  const fs::path fifo = dir / "scenario.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const CliRun from_fifo = run("validate '" + fifo.string() + "'");
  EXPECT_EQ(from_fifo.status, 2) << from_fifo.output;
  EXPECT_NE(from_fifo.output.find("FIFO"), std::string::npos) << from_fifo.output;
  const CliRun zero = run("validate /dev/zero");
  EXPECT_EQ(zero.status, 2) << zero.output;
  EXPECT_NE(zero.output.find("character device"), std::string::npos) << zero.output;
  const CliRun campaign = run("campaign '" + fifo.string() + "' --out '" + (dir / "out").string() +
                              "' --quiet --no-plots");
  EXPECT_EQ(campaign.status, 2) << campaign.output;
  fs::remove_all(dir);
}

TEST(InputFiles, NonUtf8NameIsRefusedBeforeTheRun) {
  const fs::path dir = freshDirectory("utf8");
  std::ofstream(dir / "named.yaml") << "name: caf\xe9\n" << kBase;
  const CliRun named = run("validate '" + (dir / "named.yaml").string() + "'");
  EXPECT_EQ(named.status, 2) << named.output;
  EXPECT_NE(named.output.find("not valid UTF-8"), std::string::npos) << named.output;
  // The default name is the file's stem, which the file's own check does not see.
  const fs::path stem = dir / "caf\xe9.yaml";
  std::ofstream(stem) << kBase;
  const CliRun replay = run("replay '" + stem.string() + "' --out '" + (dir / "out").string() +
                            "' --quiet --no-plots");
  EXPECT_EQ(replay.status, 2) << replay.output;
  EXPECT_NE(replay.output.find("name: must be UTF-8"), std::string::npos) << replay.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// A PNG whose header claims `side`² pixels; the data is a single empty row, which only a
// check of the header before decoding can reject without allocating side² bytes.
void writePngHeader(const fs::path& path, unsigned side) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  auto be32 = [&](unsigned v) {
    for (int shift = 24; shift >= 0; shift -= 8) png += static_cast<char>((v >> shift) & 0xff);
  };
  be32(13);
  png += "IHDR";
  be32(side);
  be32(side);
  png += std::string("\x08\x00\x00\x00\x00", 5);
  be32(0);  // CRC, unchecked by the header reader
  std::ofstream(path, std::ios::binary) << png;
}

TEST(MapImages, OversizedAndTruncatedImagesAreRefusedBeforeDecoding) {
  const fs::path dir = freshDirectory("maps");
  const std::string map_keys =
      "resolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
      "free_thresh: 0.196\n";
  writePngHeader(dir / "huge.png", 30000);
  writePngHeader(dir / "wide.png", 8000);
  {
    std::ofstream pgm(dir / "short.pgm", std::ios::binary);
    pgm << "P5\n20000 800\n255\n" << std::string(1000, '\xff');
  }
  const std::pair<const char*, const char*> cases[] = {
      {"huge.png", "at most 20000 per side"},
      {"wide.png", "8000 x 8000 pixels"},
      {"short.pgm", "truncated PGM"},
  };
  for (const auto& [image, fragment] : cases) {
    SCOPED_TRACE(image);
    std::ofstream(dir / "map.yaml") << "image: " << image << "\n" << map_keys;
    std::ofstream(dir / "scenario.yaml")
        << "map: {map_server: map.yaml}\nstart: {position: [0.5, 0.5]}\n"
           "goal: {position: [2, 2]}\n";
    const CliRun validate = run("validate '" + (dir / "scenario.yaml").string() + "'");
    EXPECT_EQ(validate.status, 2) << validate.output;
    EXPECT_NE(validate.output.find("map.yaml:1:1: image: "), std::string::npos) << validate.output;
    EXPECT_NE(validate.output.find(fragment), std::string::npos) << validate.output;
    EXPECT_LT(validate.seconds, 10.0);
  }
  fs::remove_all(dir);
}

TEST(OutputDirectory, ForceKeepsTheUsersOwnFilesInRiskplansFolders) {
  const fs::path out = freshDirectory("force");
  ASSERT_EQ(
      run("replay '" + kScenario + "' --out '" + out.string() + "' --quiet --no-plots").status, 0);
  for (const char* folder : {"figures", "plans", "fields"}) {
    fs::create_directories(out / folder);
    std::ofstream(out / folder / "mine.txt") << "keep me\n";
  }
  const CliRun forced =
      run("replay '" + kScenario + "' --out '" + out.string() + "' --quiet --no-plots --force");
  EXPECT_EQ(forced.status, 0) << forced.output;
  for (const char* folder : {"figures", "plans", "fields"}) {
    EXPECT_EQ(readFile(out / folder / "mine.txt"), "keep me\n") << folder;
  }
  EXPECT_TRUE(fs::exists(out / "plans" / "plan_step_0000.csv"));
  EXPECT_NE(readFile(out / "run.json").find("\"status\": \"complete\""), std::string::npos);

  // A file a run would write that riskplan did not write is a refusal, not a deletion (with
  // neither a manifest nor riskplan's run.json, nothing says riskplan wrote it).
  fs::remove(out / "riskplan_manifest.txt");
  fs::remove(out / "run.json");
  std::ofstream(out / "plans" / "plan_step_0007.csv") << "mine\n";
  const CliRun refused =
      run("replay '" + kScenario + "' --out '" + out.string() + "' --quiet --no-plots --force");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_EQ(readFile(out / "plans" / "plan_step_0007.csv"), "mine\n");
  fs::remove_all(out);
}

TEST(OutputDirectory, UnwritableOutIsBadInput) {
  const fs::path dir = freshDirectory("unwritable");
  std::ofstream(dir / "file") << "x\n";
  const CliRun r = run("replay '" + kScenario + "' --out '" + (dir / "file" / "out").string() +
                       "' --quiet --no-plots");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(lineCount(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("cannot create output directory"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Starts riskplan in the background, returns its pid (the shell execs it).
pid_t spawnCli(const std::string& arguments, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string command = memoryCap() + "exec " + std::string(RISKPLAN_CLI) + " " +
                                arguments + " > '" + log.string() + "' 2>&1";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int waitStatus(pid_t pid) {
  int raw = 0;
  waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST(Interruption, SigintAndSigtermEndAReplayWith130And143AndAnIncompleteRunJson) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal_number);
    const fs::path out = freshDirectory("signal");
    const fs::path log = out.string() + ".log";
    const pid_t pid = spawnCli("replay '" + kScenario + "' --out '" + out.string() + "'", log);
    // Interrupt once the episode is under way (its sixth progress line), well before its end.
    const auto under_way = [&] { return readFile(log).find("\nstep   5 ") != std::string::npos; };
    for (int i = 0; i < 600 && !under_way(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_TRUE(under_way()) << "no progress line 'step   5' within 12 s:\n" << readFile(log);
    kill(pid, signal_number);
    const int status = waitStatus(pid);
    EXPECT_EQ(status, 128 + signal_number) << readFile(log);
    const std::string output = readFile(log);
    EXPECT_NE(output.find("incomplete"), std::string::npos) << output;
    EXPECT_EQ(readFile(out / "run.json").find("\"complete\""), std::string::npos);
    for (const auto& entry : fs::recursive_directory_iterator(out)) {
      EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
    }
    fs::remove_all(out);
    fs::remove(log);
  }
}

TEST(Campaigns, NonEmptyForeignDirectoryAndASecondCampaignAreRefused) {
  const fs::path out = freshDirectory("campaign");
  std::ofstream(out / "notes.txt") << "mine\n";
  const CliRun foreign = run("campaign '" + kCampaign + "' --out '" + out.string() +
                             "' --episodes 1 --quiet --no-plots");
  EXPECT_EQ(foreign.status, 2) << foreign.output;
  EXPECT_NE(foreign.output.find("holds no campaign"), std::string::npos) << foreign.output;
  fs::remove(out / "notes.txt");

  // This process holds the lock, as a running campaign would.
  const int fd = open((out / "campaign.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  const CliRun second = run("campaign '" + kCampaign + "' --out '" + out.string() +
                            "' --episodes 1 --quiet --no-plots");
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_NE(second.output.find("another campaign is running"), std::string::npos) << second.output;
  EXPECT_FALSE(fs::exists(out / "episodes.csv"));
  close(fd);

  const CliRun too_many = run("campaign '" + kCampaign + "' --out '" + out.string() +
                              "' --episodes 2000000 --quiet --no-plots");
  EXPECT_EQ(too_many.status, 2) << too_many.output;
  fs::remove_all(out);
}

}  // namespace
