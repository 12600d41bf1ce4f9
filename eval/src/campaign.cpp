// Campaign runner: resumable output directory, thread pool, summaries, and the CLI command.
//
// Output directory (docs/campaigns.md):
//   campaign.json   name, fingerprints of the episode family and of every variant, α, robot
//   campaign.yaml   a copy of the campaign file of the latest run
//   episodes.csv    one row per (episode, variant); appended and flushed as runs finish,
//                   rewritten sorted with the path-length ratios when the campaign is done
//   steps.csv       one row per step of every run (same life cycle)
//   summary.md, summary.csv, figures/*.png (apps/plot_campaign.py)
//
// Decisions:
// - Steps are appended before their episode row, and on resume only rows of finished
//   episodes are kept, so a run interrupted between the two writes is simply run again.
// - A line that does not parse is tolerated only as the last line (a write cut short); a
//   malformed line elsewhere means the file is not ours, and the run stops with an error.

#include "riskplan/eval/campaign.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <new>
#include <optional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "riskplan/core/format.h"
#include "riskplan/core/version.h"
#include "riskplan/sim/interrupt.h"
#include "campaign_internal.h"

namespace riskplan {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kMaxCampaignEpisodes = 1000000;  // as the campaign file's episodes
using namespace campaign_detail;

// Lines of a CSV after its header; a final line that does not parse is dropped as a write
// cut short, any other bad line is an error. missing file → no rows.
template <typename Row, typename Parse>
std::vector<Row> readRows(const fs::path& path, const std::string& header, Parse parse) {
  std::vector<Row> rows;
  std::error_code error;
  if (!fs::exists(path, error)) return rows;
  const std::string text = readFile(path);
  std::vector<std::string> lines;
  std::size_t begin = 0;
  bool last_complete = true;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) {
      lines.push_back(text.substr(begin));
      last_complete = false;
      break;
    }
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  if (lines.empty()) return rows;
  if (lines.front() != header) {
    throw CampaignDirectoryError(path.string() +
                                 ": the header is not the one this riskplan writes; was it "
                                 "written by another version? (use --force to start over)");
  }
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const bool last = i + 1 == lines.size();
    if (last && !last_complete) break;  // cut short: its run is done again
    try {
      rows.push_back(parse(lines[i]));
    } catch (const std::exception& e) {
      if (last) break;
      throw CampaignDirectoryError(path.string() + ":" + std::to_string(i + 1) +
                                   ": malformed row (" + e.what() + "); use --force to start over");
    }
  }
  return rows;
}

using RunKey = std::pair<int, std::string>;  // (episode, variant)

// The shard a campaign.json records (none: the whole campaign).
CampaignShard storedShard(const nlohmann::json& meta, const fs::path& meta_path) {
  if (!meta.contains("shard")) return {};
  try {
    return parseCampaignShard(meta.at("shard").get<std::string>());
  } catch (const std::exception& e) {
    throw CampaignDirectoryError(meta_path.string() + ": bad \"shard\" (" + e.what() + ")");
  }
}

struct Job {
  int episode = 0;
  std::size_t variant = 0;
  bool bitstar = false;
};

// Throws CampaignDirectoryError when the stored campaign is not this one.
void checkStoredCampaign(const CampaignConfig& config, const CampaignShard& shard,
                         const fs::path& meta_path) {
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(readFile(meta_path));
  } catch (const std::exception& e) {
    throw CampaignDirectoryError(meta_path.string() + ": unreadable (" + e.what() +
                                 "); use --force to start over");
  }
  const std::string hint =
      "; use another --out directory, or --force to discard the earlier results";
  const std::string stored_family = meta.value("family_fingerprint", "");
  if (stored_family != config.family_fingerprint) {
    throw CampaignDirectoryError(
        meta_path.parent_path().string() + " holds results of a different campaign ('" +
        meta.value("name", std::string("?")) + "' from " + meta.value("config", std::string("?")) +
        "): the episode rules, seed, base scenario or riskplan version differ" + hint);
  }
  if (!meta.contains("variants") || !meta["variants"].is_array()) {
    throw CampaignDirectoryError(meta_path.string() + ": no variant list" + hint);
  }
  const CampaignShard stored_shard = storedShard(meta, meta_path);
  if (!(stored_shard == shard)) {
    auto what = [](const CampaignShard& s) {
      return s.whole() ? std::string("the whole campaign") : "shard " + s.str();
    };
    throw CampaignDirectoryError(meta_path.parent_path().string() + " holds " +
                                 what(stored_shard) + " of this campaign, not " + what(shard) +
                                 hint);
  }
  for (const auto& stored : meta["variants"]) {
    const std::string name = stored.value("name", "");
    const auto it = std::find_if(config.variants.begin(), config.variants.end(),
                                 [&](const CampaignVariant& v) { return v.name == name; });
    if (it == config.variants.end()) {
      throw CampaignDirectoryError(meta_path.parent_path().string() +
                                   " holds results of variant '" + name +
                                   "', which this campaign file no longer has" + hint);
    }
    if (stored.value("fingerprint", "") != it->fingerprint) {
      throw CampaignDirectoryError(meta_path.parent_path().string() + ": variant '" + name +
                                   "' was defined differently in the earlier run" + hint);
    }
  }
}

std::string formatDuration(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return "--:--";
  const long total = std::lround(seconds);
  char buffer[32];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
                  total % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%ld:%02ld", total / 60, total % 60);
  }
  return buffer;
}

}  // namespace

std::string CampaignShard::str() const {
  return std::to_string(index) + "/" + std::to_string(count);
}

bool operator==(const CampaignShard& a, const CampaignShard& b) {
  return a.index == b.index && a.count == b.count;
}

CampaignShard parseCampaignShard(const std::string& text) {
  const std::string usage =
      "--shard must be K/N with 0 <= K < N: shard K of N runs the episodes i with "
      "i mod N = K (K counts from 0, as SLURM_ARRAY_TASK_ID), got '" + text + "'";
  const std::size_t slash = text.find('/');
  auto number = [&](const std::string& digits) {
    if (digits.empty() || digits.size() > 7 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      throw std::invalid_argument(usage);
    }
    return std::stoi(digits);
  };
  if (slash == std::string::npos) throw std::invalid_argument(usage);
  CampaignShard shard;
  shard.index = number(text.substr(0, slash));
  shard.count = number(text.substr(slash + 1));
  if (shard.count < 1 || shard.count > kMaxCampaignEpisodes) {
    throw std::invalid_argument("--shard " + text + ": N must be in [1, " +
                                std::to_string(kMaxCampaignEpisodes) + "], got " +
                                std::to_string(shard.count));
  }
  if (shard.index >= shard.count) {
    throw std::invalid_argument("--shard " + text + ": K must be in [0, " +
                                std::to_string(shard.count - 1) +
                                "] (shards count from 0, as SLURM_ARRAY_TASK_ID), got " +
                                std::to_string(shard.index));
  }
  return shard;
}

namespace campaign_detail {

DirectoryLock::DirectoryLock(const fs::path& dir, bool shared) {
  const fs::path path = dir / kLockFile;
  std::error_code error;
  if (shared && !fs::exists(path, error)) return;
  fd_ = shared ? ::open(path.c_str(), O_RDONLY | O_CLOEXEC)
               : ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw CampaignDirectoryError("cannot open " + path.string() + ": " + std::strerror(errno));
  }
  if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw CampaignDirectoryError(
        shared ? "a campaign is still running in " + dir.string() + " (it holds " + kLockFile +
                     "); merge it when it has finished"
               : "another campaign is running in " + dir.string() + " (it holds " + kLockFile +
                     "); wait for it to finish");
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeFileAtomic(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw std::runtime_error("cannot replace " + path.string() + ": " + error.message());
}

std::vector<CampaignEpisodeRow> readEpisodeRows(const fs::path& path) {
  return readRows<CampaignEpisodeRow>(path, campaignEpisodeHeader(),
                                      [](const std::string& l) { return parseEpisodeRow(l); });
}

std::vector<CampaignStepRow> readStepRows(const fs::path& path) {
  return readRows<CampaignStepRow>(path, campaignStepHeader(),
                                   [](const std::string& l) { return parseStepRow(l); });
}

std::string metaJson(const CampaignConfig& config, const CampaignShard& shard) {
  nlohmann::ordered_json meta;
  meta["name"] = config.name;
  meta["description"] = config.description;
  meta["config"] = config.file;
  meta["base_scenario"] = config.base_scenario_path;
  meta["riskplan_version"] = versionString();
  meta["family_fingerprint"] = config.family_fingerprint;
  meta["episodes"] = config.episodes;
  if (!shard.whole()) meta["shard"] = shard.str();
  meta["seed"] = config.seed;
  meta["alpha"] = config.base.risk.cost.alpha;
  meta["robot"] = toString(config.base.robot.type);
  nlohmann::ordered_json variants = nlohmann::ordered_json::array();
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const CampaignVariant& variant = config.variants[v];
    variants.push_back({{"name", variant.name},
                        {"planner", toString(variant.kind)},
                        {"setting", variantSetting(config, v)},
                        {"fingerprint", variant.fingerprint}});
  }
  meta["variants"] = variants;
  meta["oracle"] = config.oracleIndex() >= 0 ? config.variants[config.oracleIndex()].name : "";
  return meta.dump(2) + "\n";
}

void removeCampaignFiles(const fs::path& dir) {
  std::error_code error;
  // Only the campaign's own files: figures/ may hold the user's files too.
  for (const char* entry :
       {kEpisodesFile, kStepsFile, kMetaFile, kConfigCopy, kSummaryMd, kSummaryCsv}) {
    if (!fs::is_directory(fs::symlink_status(dir / entry, error))) fs::remove(dir / entry, error);
  }
  std::ifstream figures(dir / kFigureManifest);
  std::string line;
  while (std::getline(figures, line)) {
    if (line.rfind(std::string(kFigures) + "/", 0) != 0 || line.find("..") != std::string::npos) {
      continue;
    }
    fs::remove(dir / line, error);
  }
  figures.close();
  fs::remove(dir / kFigureManifest, error);
  fs::remove(dir / kFigures, error);  // only when empty
}

std::vector<VariantSummary> writeCampaignResults(const CampaignConfig& config, const fs::path& dir,
                                                 std::vector<CampaignEpisodeRow>& rows,
                                                 std::vector<CampaignStepRow>& steps,
                                                 const std::string& made_by,
                                                 const std::string& timing_note,
                                                 const std::string& partial_note) {
  std::map<std::string, std::size_t> order;
  for (std::size_t v = 0; v < config.variants.size(); ++v) order[config.variants[v].name] = v;
  auto rank = [&](int episode, const std::string& variant) {
    const auto it = order.find(variant);
    return std::make_pair(episode, it == order.end() ? order.size() : it->second);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
    return rank(a.episode, a.variant) < rank(b.episode, b.variant);
  });
  std::stable_sort(steps.begin(), steps.end(), [&](const auto& a, const auto& b) {
    return std::make_pair(rank(a.episode, a.variant), a.step) <
           std::make_pair(rank(b.episode, b.variant), b.step);
  });
  const std::vector<VariantSummary> summary = summarizeCampaign(config, rows, steps);
  {
    std::string text = campaignEpisodeHeader() + "\n";
    for (const CampaignEpisodeRow& row : rows) text += toCsv(row) + "\n";
    writeFileAtomic(dir / kEpisodesFile, text);
    text = campaignStepHeader() + "\n";
    for (const CampaignStepRow& step : steps) text += toCsv(step) + "\n";
    writeFileAtomic(dir / kStepsFile, text);
  }

  std::ostringstream md;
  md << "# Campaign " << config.name << "\n\n";
  if (!config.description.empty()) md << config.description << "\n\n";
  md << config.episodes << " episodes × " << config.variants.size() << " variants; base scenario `"
     << config.base_scenario_path << "` (" << toString(config.base.robot.type)
     << " robot), α = " << formatSignificant(config.base.risk.cost.alpha, 6) << ", seed " << config.seed
     << ". Made by `" << made_by << "` (riskplan " << versionString() << ").\n\n";
  if (!partial_note.empty()) md << partial_note << "\n\n";
  md << summaryMarkdown(config, summary);
  md << "\nsuccess: goal reached, no collision and max g ≤ α. Rates of collision and of max g > α, "
        "and the exposure statistics, are over the runs that ran; length / oracle is the mean "
        "over episodes in which both reached the goal. Brackets: 95 % Wilson intervals. "
        "Plan times are wall clock (every "
        "planning call, the first plan included), measured "
     << timing_note << ".\n";
  if (config.variants.size() > 1) {
    md << "\n## Paired, episode by episode\n\nIn how many episodes one variant succeeded "
          "(or exceeded α) and the other did not; McNemar p: the exact two-sided sign test of "
          "that split (small p: the difference is unlikely to be chance).\n\n"
       << pairedMarkdown(config, rows);
  }
  writeFileAtomic(dir / kSummaryMd, md.str());
  writeFileAtomic(dir / kSummaryCsv, summaryCsv(summary));
  return summary;
}

int plotCampaign(const std::string& python, const std::string& script, const std::string& dir,
                 bool quiet, const std::string& who, std::ostream& err,
                 const std::vector<std::string>& arguments) {
  std::vector<std::string> command = {python, script, dir};
  command.insert(command.end(), arguments.begin(), arguments.end());
  if (quiet) command.push_back("--quiet");
  const fs::path figures = fs::path(dir) / kFigures;
  std::set<std::string> before;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(figures, ec)) {
    before.insert(entry.path().filename().string());
  }
  std::string error;
  const int status = runChildProcess(command, &error);
  {
    std::ofstream manifest(fs::path(dir) / kFigureManifest, std::ios::app);
    for (const auto& entry : fs::directory_iterator(figures, ec)) {
      const std::string name = entry.path().filename().string();
      if (!before.count(name)) manifest << kFigures << "/" << name << "\n";
    }
  }
  if (status != 0) {
    err << who << ": plotting failed ("
        << (error.empty() ? "exit status " + std::to_string(status) : error) << ": " << python
        << " " << script << " " << dir << ")\n";
    return 3;
  }
  return 0;
}

}  // namespace campaign_detail

CampaignRunReport runCampaign(const CampaignConfig& config, const CampaignRunOptions& options) {
  const auto started = Clock::now();
  if (options.out_dir.empty()) throw CampaignDirectoryError("no output directory given");
  const fs::path dir(options.out_dir);
  std::error_code error;
  if (fs::exists(dir, error) && !fs::is_directory(dir, error)) {
    throw CampaignDirectoryError("'" + dir.string() + "' exists and is not a directory");
  }
  fs::create_directories(dir, error);
  if (error) {
    throw std::runtime_error("cannot create " + dir.string() + ": " + error.message());
  }
  std::optional<DirectoryLock> lock;
  if (options.lock) lock.emplace(dir);
  const fs::path episodes_path = dir / kEpisodesFile;
  const fs::path steps_path = dir / kStepsFile;
  const fs::path meta_path = dir / kMetaFile;
  if (!options.force && !fs::exists(meta_path, error)) {
    for (const auto& entry : fs::directory_iterator(dir, error)) {
      const std::string name = entry.path().filename().string();
      if (name == kLockFile) continue;
      throw CampaignDirectoryError(dir.string() + " is not empty and holds no campaign (no " +
                                   kMetaFile + "); use another --out directory, or --force to "
                                   "write the campaign's files into it");
    }
  }
  if (options.force) removeCampaignFiles(dir);
  const CampaignShard& shard = options.shard;
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw CampaignDirectoryError("shard " + shard.str() + ": K must be in [0, N)");
  }
  if (fs::exists(meta_path, error)) {
    checkStoredCampaign(config, shard, meta_path);
  } else if (fs::exists(episodes_path, error) || fs::exists(steps_path, error)) {
    throw CampaignDirectoryError(dir.string() + " has " + kEpisodesFile + " or " + kStepsFile +
                                 " but no " + kMetaFile +
                                 ", so they cannot be matched to this campaign; use --force to "
                                 "start over");
  }

  // Earlier results: finished runs, and the steps of those runs only.
  std::vector<CampaignEpisodeRow> rows = readEpisodeRows(episodes_path);
  std::set<RunKey> finished;
  {
    std::vector<CampaignEpisodeRow> unique;
    for (CampaignEpisodeRow& row : rows) {
      if (finished.insert({row.episode, row.variant}).second) unique.push_back(std::move(row));
    }
    rows = std::move(unique);
  }
  std::vector<CampaignStepRow> steps;
  for (CampaignStepRow& step : readStepRows(steps_path)) {
    if (finished.count({step.episode, step.variant})) steps.push_back(std::move(step));
  }
  {
    std::string text = campaignEpisodeHeader() + "\n";
    for (const CampaignEpisodeRow& row : rows) text += toCsv(row) + "\n";
    writeFileAtomic(episodes_path, text);
    text = campaignStepHeader() + "\n";
    for (const CampaignStepRow& step : steps) text += toCsv(step) + "\n";
    writeFileAtomic(steps_path, text);
  }
  writeFileAtomic(meta_path, metaJson(config, shard));
  writeFileAtomic(dir / kConfigCopy, readFile(config.file));

  // Pending runs, in (episode, variant) order; their episodes drawn up front so that a rule
  // that cannot be met stops the campaign before anything runs.
  std::vector<Job> pending;
  std::vector<int> to_draw;
  int shard_episodes = 0;
  for (int e = 0; e < config.episodes; ++e) {
    if (!shard.holds(e)) continue;
    ++shard_episodes;
    for (std::size_t v = 0; v < config.variants.size(); ++v) {
      if (finished.count({e, config.variants[v].name})) continue;
      pending.push_back({e, v, config.variants[v].kind == VariantKind::kBitStar});
      if (to_draw.empty() || to_draw.back() != e) to_draw.push_back(e);
    }
  }
  std::map<int, EpisodeDraw> draws;
  for (EpisodeDraw& draw : drawEpisodes(config, to_draw))
    draws.emplace(draw.episode, std::move(draw));

  CampaignRunReport report;
  report.total = shard_episodes * static_cast<int>(config.variants.size());
  report.skipped = report.total - static_cast<int>(pending.size());
  report.threads_requested = std::max(
      1, options.threads > 0 ? options.threads
                             : static_cast<int>(std::thread::hardware_concurrency()));
  const int threads =
      std::min(report.threads_requested, std::max(1, static_cast<int>(pending.size())));
  report.threads = threads;

  std::ofstream episodes_out(episodes_path, std::ios::app);
  std::ofstream steps_out(steps_path, std::ios::app);
  if (!episodes_out || !steps_out) {
    throw std::runtime_error("cannot append to " + episodes_path.string());
  }

  std::mutex mutex;
  std::condition_variable changed;
  bool bitstar_running = false;
  std::size_t next_hint = 0;
  std::vector<bool> taken(pending.size(), false);
  int finished_now = 0;
  std::string fatal;
  const auto session_start = Clock::now();

  auto progress = [&](int episode, const std::string& variant) {
    if (!options.progress) return;
    CampaignProgress p;
    p.total = report.total;
    p.skipped = report.skipped;
    p.done = report.skipped + finished_now;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - session_start).count();
    if (finished_now > 0) {
      p.eta_s = p.elapsed_s / finished_now * (static_cast<int>(pending.size()) - finished_now);
    }
    p.episode = episode;
    p.variant = variant;
    options.progress(p);
  };
  progress(-1, "");

  auto worker = [&]() {
    std::unique_lock<std::mutex> lock(mutex);
    while (true) {
      if (!fatal.empty()) return;
      // The first job not taken, skipping BIT* jobs while a BIT* run is going.
      std::size_t pick = pending.size();
      bool any_left = false;
      for (std::size_t i = next_hint; i < pending.size(); ++i) {
        if (taken[i]) continue;
        any_left = true;
        if (pending[i].bitstar && bitstar_running) continue;
        pick = i;
        break;
      }
      if (!any_left) return;
      if (pick == pending.size()) {
        changed.wait(lock);
        continue;
      }
      taken[pick] = true;
      while (next_hint < pending.size() && taken[next_hint]) ++next_hint;
      const Job job = pending[pick];
      if (job.bitstar) bitstar_running = true;
      lock.unlock();

      CampaignRun run =
          campaign_detail::runDrawnEpisode(config, draws.at(job.episode), job.variant);

      lock.lock();
      if (job.bitstar) bitstar_running = false;
      for (const CampaignStepRow& step : run.steps) steps_out << toCsv(step) << '\n';
      steps_out.flush();
      episodes_out << toCsv(run.row) << '\n';
      episodes_out.flush();
      if (!steps_out || !episodes_out) {
        fatal = "cannot write to " + dir.string();
      }
      steps.insert(steps.end(), run.steps.begin(), run.steps.end());
      rows.push_back(std::move(run.row));
      ++finished_now;
      progress(job.episode, config.variants[job.variant].name);
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& thread : pool) thread.join();
  episodes_out.close();
  steps_out.close();
  if (!fatal.empty()) throw std::runtime_error(fatal);
  report.run = finished_now;

  // Sorted, with ratios, and the summaries.
  std::ostringstream timing;
  timing << "with " << threads << " worker thread(s) on this machine";
  if (report.skipped > 0) {
    timing << " for the " << pending.size() << " run(s) of this session; the " << report.skipped
           << " resumed run(s) were timed in the session that ran them";
  }
  std::string partial;
  if (!shard.whole()) {
    partial = "**Partial: shard " + shard.str() + "** of the campaign, the episodes i with i mod " +
              std::to_string(shard.count) + " = " + std::to_string(shard.index) + " (" +
              std::to_string(shard_episodes) + " of " + std::to_string(config.episodes) +
              "); `riskplan campaign merge` combines the " + std::to_string(shard.count) +
              " shards into the whole campaign's results.";
  }
  report.summary = writeCampaignResults(
      config, dir, rows, steps,
      options.command.empty() ? "riskplan campaign " + config.file + " --out " + options.out_dir
                              : options.command,
      timing.str(), partial);
  for (const CampaignEpisodeRow& row : rows) report.errors += !row.error.empty();
  report.rows = std::move(rows);
  report.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return report;
}

namespace {

// Progress on err: one updating line on a terminal, otherwise a line per 10 % (or per
// 30 s) and at the end.
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& err, bool tty, std::string name)
      : err_(err), tty_(tty), name_(std::move(name)) {}

  void operator()(const CampaignProgress& p) {
    if (p.episode < 0) {
      err_ << "campaign " << name_ << ": " << p.total << " runs";
      if (p.skipped) err_ << ", " << p.skipped << " already done";
      err_ << "\n" << std::flush;
      last_line_ = std::chrono::steady_clock::now();
      return;
    }
    const double fraction = p.total ? static_cast<double>(p.done) / p.total : 1.0;
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(std::lround(fraction * kWidth));
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar += std::string(static_cast<std::size_t>(kWidth - filled), '.');
      char line[256];
      std::snprintf(line, sizeof(line), "\r[%s] %d/%d %3.0f%%  elapsed %s  ETA %s  (%d %s)",
                    bar.c_str(), p.done, p.total, 100.0 * fraction,
                    formatDuration(p.elapsed_s).c_str(), formatDuration(p.eta_s).c_str(), p.episode,
                    p.variant.c_str());
      std::string text = line;
      if (text.size() < width_) text += std::string(width_ - text.size(), ' ');
      width_ = std::max(width_, text.size());
      err_ << text << (p.done == p.total ? "\n" : "") << std::flush;
      return;
    }
    const int decile = static_cast<int>(std::floor(10.0 * fraction));
    const auto now = std::chrono::steady_clock::now();
    const bool due = decile > last_decile_ ||
                     std::chrono::duration<double>(now - last_line_).count() >= 30.0 ||
                     p.done == p.total;
    if (!due) return;
    last_decile_ = decile;
    last_line_ = now;
    err_ << "campaign " << name_ << ": " << p.done << "/" << p.total << " runs ("
         << static_cast<int>(std::lround(100.0 * fraction)) << " %), elapsed "
         << formatDuration(p.elapsed_s) << ", ETA " << formatDuration(p.eta_s) << "\n"
         << std::flush;
  }

 private:
  std::ostream& err_;
  bool tty_;
  std::string name_;
  std::size_t width_ = 0;
  int last_decile_ = 0;
  std::chrono::steady_clock::time_point last_line_;
};

}  // namespace

int campaignCommand(const CampaignCommandOptions& options, std::ostream& out, std::ostream& err) {
  CampaignConfig config;
  try {
    config = loadCampaign(options.config_path);
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << options.config_path << ": " << e.what() << "\n";
    return 2;
  }
  if (options.out_dir.empty()) {
    err << "riskplan campaign: --out DIR is required\n";
    return 2;
  }
  if (options.threads < 0) {
    err << "riskplan campaign: --threads must be >= 0 (0: one per core), got " << options.threads
        << "\n";
    return 2;
  }
  if (options.episodes) {
    if (*options.episodes < 1 || *options.episodes > kMaxCampaignEpisodes) {
      err << "riskplan campaign: --episodes must be in [1, " << kMaxCampaignEpisodes << "], got "
          << *options.episodes << "\n";
      return 2;
    }
    config.episodes = *options.episodes;
  }
  CampaignShard shard;
  if (options.shard) {
    try {
      shard = parseCampaignShard(*options.shard);
    } catch (const std::invalid_argument& e) {
      err << "riskplan campaign: " << e.what() << "\n";
      return 2;
    }
  }

  CampaignRunOptions run;
  run.out_dir = options.out_dir;
  run.threads = options.threads;
  run.force = options.force;
  run.shard = shard;
  run.command = "riskplan campaign " + options.config_path + " --out " + options.out_dir;
  if (options.episodes) run.command += " --episodes " + std::to_string(*options.episodes);
  if (!shard.whole()) run.command += " --shard " + shard.str();
  if (options.threads > 0) run.command += " --threads " + std::to_string(options.threads);
  std::optional<DirectoryLock> lock;
  ProgressPrinter printer(err, options.tty,
                          config.name + (shard.whole() ? "" : " shard " + shard.str()));
  if (!options.quiet) run.progress = [&printer](const CampaignProgress& p) { printer(p); };

  setInterruptMessage("the campaign in " + options.out_dir +
                      " is incomplete; run the same command again to resume it");
  CampaignRunReport report;
  try {
    // The lock covers the plotting too, so it is taken here rather than in runCampaign.
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec) {
      err << "riskplan campaign: cannot create output directory '" << options.out_dir
          << "': " << ec.message() << "\n";
      return 2;
    }
    lock.emplace(options.out_dir);
    run.lock = false;
    report = runCampaign(config, run);
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const CampaignDirectoryError& e) {
    err << "riskplan campaign: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    err << "riskplan campaign: out of memory (see the size limits in docs/scenarios.md)\n";
    return 3;
  } catch (const std::exception& e) {
    err << "riskplan campaign: " << e.what() << "\n";
    return 3;
  }

  if (options.plots) {
    const int status = plotCampaign(options.python, options.plot_script, options.out_dir,
                                    options.quiet, "riskplan campaign", err,
                                    options.plot_arguments);
    if (status != 0) return status;
  }
  if (report.errors) {
    err << "riskplan campaign: " << report.errors
        << " run(s) could not run; see the error column of " << options.out_dir
        << "/episodes.csv\n";
  }
  if (!options.quiet) {
    out << summaryMarkdown(config, report.summary);
    out << report.run << " runs in " << std::fixed << std::setprecision(1) << report.wall_time_s
        << " s on " << report.threads << " thread(s)";
    if (report.threads < report.threads_requested) {
      out << " (" << report.threads_requested << " requested, " << report.run
          << " run(s) to do)";
    }
    if (report.skipped) out << ", " << report.skipped << " resumed";
    out << "; outputs in " << options.out_dir << " (summary.md, summary.csv, episodes.csv, "
        << "steps.csv" << (options.plots ? ", figures/" : "") << ")\n";
  }
  return 0;
}

}  // namespace riskplan
