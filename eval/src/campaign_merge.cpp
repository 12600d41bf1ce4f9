// Merging campaign shards (docs/campaigns.md#on-a-cluster): N directories written by
// `riskplan campaign FILE --shard K/N` become the directory one whole run would have written.
//
// Decisions:
// - What the shards claim (campaign.json "shard") is checked before any row is read: the
//   claims must cover every episode exactly once, so a missing or repeated shard is named as
//   such rather than as a list of absent rows. Then every shard must hold all its runs.
// - The rows are parsed and written again by the same toCsv as a whole run, which prints the
//   shortest decimal that reads back to the same double: every value survives exactly, and
//   sorting and the path-length ratios (within an episode, so within a shard) are redone by
//   the same code (writeCampaignResults) as at the end of runCampaign.
// - Each input is read under a shared flock of its campaign.lock: a shard still running
//   holds the exclusive one, and merging its half-written rows is refused.

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "riskplan/eval/campaign.h"
#include "campaign_internal.h"

namespace riskplan {

namespace {

namespace fs = std::filesystem;
using namespace campaign_detail;

constexpr std::size_t kListedEpisodes = 12;  // episodes named in an error before "..."

// "0, 3, 6" or "0, 3, ..., 33 (12 episodes)".
std::string episodeList(const std::vector<int>& episodes) {
  std::ostringstream text;
  for (std::size_t i = 0; i < episodes.size() && i < kListedEpisodes; ++i) {
    text << (i ? ", " : "") << episodes[i];
  }
  if (episodes.size() > kListedEpisodes) {
    text << ", ... " << episodes.back() << " (" << episodes.size() << " episodes)";
  }
  return text.str();
}

struct Input {
  fs::path dir;
  nlohmann::json meta;
  CampaignShard shard;
  std::unique_ptr<DirectoryLock> lock;  // shared: no campaign is writing it meanwhile
  std::string label() const {
    return dir.string() + (shard.whole() ? " (a whole run)" : " (shard " + shard.str() + ")");
  }
};

Input readInput(const std::string& path) {
  Input input;
  input.dir = path;
  std::error_code error;
  if (!fs::is_directory(input.dir, error)) {
    throw CampaignDirectoryError("'" + path + "' is not a directory");
  }
  const fs::path meta_path = input.dir / kMetaFile;
  if (!fs::is_regular_file(meta_path, error)) {
    throw CampaignDirectoryError(path + " is not a campaign directory (no " + kMetaFile +
                                 "); give the directories `riskplan campaign FILE --shard K/N "
                                 "--out DIR` wrote");
  }
  input.lock = std::make_unique<DirectoryLock>(input.dir, /*shared=*/true);
  try {
    input.meta = nlohmann::json::parse(readFile(meta_path));
    if (!input.meta.is_object()) throw std::invalid_argument("not a JSON object");
    if (input.meta.contains("shard")) {
      input.shard = parseCampaignShard(input.meta.at("shard").get<std::string>());
    }
  } catch (const std::exception& e) {
    throw CampaignDirectoryError(meta_path.string() + ": unreadable (" + e.what() + ")");
  }
  return input;
}

// (name, fingerprint) of every variant, in order.
std::vector<std::pair<std::string, std::string>> storedVariants(const nlohmann::json& meta) {
  std::vector<std::pair<std::string, std::string>> variants;
  if (!meta.contains("variants") || !meta["variants"].is_array()) return variants;
  for (const auto& v : meta["variants"]) {
    variants.emplace_back(v.value("name", ""), v.value("fingerprint", ""));
  }
  return variants;
}

std::string variantNames(const std::vector<std::pair<std::string, std::string>>& variants) {
  std::string names;
  for (const auto& v : variants) names += (names.empty() ? "" : ", ") + v.first;
  return names.empty() ? "none" : names;
}

// Throws when b is not a run of the campaign a ran: episode family, episode count, variants.
void checkSameCampaign(const Input& a, const Input& b) {
  const std::string prefix =
      a.dir.string() + " and " + b.dir.string() + " are not runs of the same campaign: ";
  if (a.meta.value("family_fingerprint", "") != b.meta.value("family_fingerprint", "")) {
    throw CampaignDirectoryError(prefix + "the episode rules, seed, base scenario or riskplan "
                                 "version differ ('" + a.meta.value("name", std::string("?")) +
                                 "' from " + a.meta.value("config", std::string("?")) + ", '" +
                                 b.meta.value("name", std::string("?")) + "' from " +
                                 b.meta.value("config", std::string("?")) + ")");
  }
  const int episodes_a = a.meta.value("episodes", -1);
  const int episodes_b = b.meta.value("episodes", -1);
  if (episodes_a != episodes_b) {
    throw CampaignDirectoryError(prefix + "they ran " + std::to_string(episodes_a) + " and " +
                                 std::to_string(episodes_b) +
                                 " episodes (give every shard the same --episodes)");
  }
  const auto variants_a = storedVariants(a.meta);
  const auto variants_b = storedVariants(b.meta);
  if (variants_a != variants_b) {
    std::string what = "their variants differ (" + variantNames(variants_a) + " against " +
                       variantNames(variants_b) + ")";
    for (const auto& v : variants_a) {
      const auto it = std::find_if(variants_b.begin(), variants_b.end(),
                                   [&](const auto& w) { return w.first == v.first; });
      if (it != variants_b.end() && it->second != v.second) {
        what = "variant '" + v.first + "' is defined differently";
        break;
      }
    }
    throw CampaignDirectoryError(prefix + what);
  }
}

}  // namespace

CampaignMergeReport mergeCampaignShards(const CampaignMergeOptions& options) {
  if (options.inputs.empty()) throw CampaignDirectoryError("no shard directories to merge");
  if (options.out_dir.empty()) throw CampaignDirectoryError("no output directory given");
  std::vector<Input> inputs;
  std::error_code error;
  for (const std::string& path : options.inputs) {
    for (const Input& earlier : inputs) {
      if (fs::equivalent(earlier.dir, path, error)) {
        throw CampaignDirectoryError(path + " is given twice (as " + earlier.dir.string() + ")");
      }
    }
    inputs.push_back(readInput(path));
  }
  for (std::size_t i = 1; i < inputs.size(); ++i) checkSameCampaign(inputs[0], inputs[i]);

  // The campaign file, which must still define what the shards ran.
  const nlohmann::json& meta = inputs[0].meta;
  const std::string config_path =
      options.config_path.empty() ? meta.value("config", std::string()) : options.config_path;
  if (config_path.empty()) {
    throw CampaignDirectoryError(inputs[0].dir.string() + "/" + kMetaFile +
                                 " names no campaign file; pass it with --config FILE");
  }
  if (!fs::exists(config_path, error)) {
    throw CampaignDirectoryError(
        "the campaign file " + config_path + " (" +
        (options.config_path.empty() ? "recorded in " + inputs[0].dir.string() + "/" + kMetaFile
                                     : std::string("--config")) +
        ") does not exist; run the merge from the directory the shards ran in, or pass the "
        "file with --config FILE");
  }
  CampaignMergeReport report;
  report.config = loadCampaign(config_path);
  CampaignConfig& config = report.config;
  config.episodes = meta.value("episodes", 0);
  {
    Input current;
    current.dir = config_path;
    current.meta = nlohmann::json::parse(metaJson(config, {}));
    try {
      checkSameCampaign(inputs[0], current);
    } catch (const CampaignDirectoryError& e) {
      throw CampaignDirectoryError(
          "the campaign file " + config_path + " no longer defines the campaign " +
          inputs[0].dir.string() + " ran (" + e.what() +
          "); merge with the file the shards ran, --config FILE");
    }
  }
  if (config.episodes < 1) {
    throw CampaignDirectoryError(inputs[0].dir.string() + "/" + kMetaFile +
                                 ": no episode count");
  }

  // What the shards claim: every episode exactly once.
  const int episodes = config.episodes;
  std::vector<int> owner(static_cast<std::size_t>(episodes), -1);
  std::map<std::pair<int, int>, std::vector<int>> overlaps;  // (input, input) → episodes
  std::vector<int> missing;
  for (int e = 0; e < episodes; ++e) {
    for (int i = 0; i < static_cast<int>(inputs.size()); ++i) {
      if (!inputs[i].shard.holds(e)) continue;
      if (owner[e] < 0) {
        owner[e] = i;
      } else {
        overlaps[{owner[e], i}].push_back(e);
      }
    }
    if (owner[e] < 0) missing.push_back(e);
  }
  if (!overlaps.empty()) {
    const auto& [pair, list] = *overlaps.begin();
    throw CampaignDirectoryError(inputs[pair.first].label() + " and " +
                                 inputs[pair.second].label() + " both hold episodes " +
                                 episodeList(list) + "; give every shard once");
  }
  if (!missing.empty()) {
    std::string shards;
    const int count = inputs[0].shard.count;
    const bool same_count = std::all_of(inputs.begin(), inputs.end(),
                                        [&](const Input& in) { return in.shard.count == count; });
    if (same_count) {
      std::set<int> given;
      for (const Input& in : inputs) given.insert(in.shard.index);
      for (int k = 0; k < count; ++k) {
        if (!given.count(k)) shards += (shards.empty() ? "" : ", ") + std::to_string(k) + "/" +
                                       std::to_string(count);
      }
      shards = "; missing: shard " + shards;
    }
    throw CampaignDirectoryError("the inputs leave episodes " + episodeList(missing) +
                                 " of " + std::to_string(episodes) + " out" + shards);
  }

  // The rows: each input must hold every run of its episodes.
  std::vector<CampaignEpisodeRow> rows;
  std::vector<CampaignStepRow> steps;
  std::map<std::string, std::size_t> variant_index;
  for (std::size_t v = 0; v < config.variants.size(); ++v) variant_index[config.variants[v].name] = v;
  for (int i = 0; i < static_cast<int>(inputs.size()); ++i) {
    const Input& input = inputs[i];
    std::set<std::pair<int, std::string>> finished;
    for (CampaignEpisodeRow& row : readEpisodeRows(input.dir / kEpisodesFile)) {
      if (row.episode < 0 || row.episode >= episodes) continue;  // beyond the count: left out
      if (!variant_index.count(row.variant)) continue;
      if (owner[row.episode] != i) {
        throw CampaignDirectoryError(input.label() + " holds a row of episode " +
                                     std::to_string(row.episode) + ", which is not one of its "
                                     "episodes; was " + kEpisodesFile + " edited?");
      }
      if (finished.insert({row.episode, row.variant}).second) rows.push_back(std::move(row));
    }
    std::vector<std::string> unfinished;
    int lacking = 0;
    for (int e = input.shard.index; e < episodes; e += input.shard.count) {
      std::string variants;
      for (const CampaignVariant& v : config.variants) {
        if (finished.count({e, v.name})) continue;
        variants += (variants.empty() ? "" : " ") + v.name;
        ++lacking;
      }
      if (!variants.empty() && unfinished.size() < kListedEpisodes) {
        unfinished.push_back("episode " + std::to_string(e) + ": " + variants);
      }
    }
    if (lacking > 0) {
      std::string list;
      for (const std::string& u : unfinished) list += (list.empty() ? "" : "; ") + u;
      throw CampaignDirectoryError(
          input.label() + " is unfinished: " + std::to_string(lacking) +
          " run(s) missing (" + list + (lacking > static_cast<int>(unfinished.size()) ? "; ..." : "") +
          "); resume it with the command that made it (in its summary.md, or `riskplan campaign " +
          config_path + " --out " + input.dir.string() +
          (input.shard.whole() ? std::string() : " --shard " + input.shard.str()) + "`)");
    }
    for (CampaignStepRow& step : readStepRows(input.dir / kStepsFile)) {
      if (finished.count({step.episode, step.variant})) steps.push_back(std::move(step));
    }
    report.shards.push_back(input.shard);
  }

  // The output directory: as the campaign command, never over anything without --force.
  const fs::path out(options.out_dir);
  if (fs::exists(out, error)) {
    if (!fs::is_directory(out, error)) {
      throw CampaignDirectoryError("'" + out.string() + "' exists and is not a directory");
    }
    for (const Input& input : inputs) {
      if (fs::equivalent(input.dir, out, error)) {
        throw CampaignDirectoryError("--out " + out.string() + " is one of the inputs; merge "
                                     "into another directory");
      }
    }
    if (!options.force) {
      for (const auto& entry : fs::directory_iterator(out, error)) {
        if (entry.path().filename() == kLockFile) continue;
        throw CampaignDirectoryError(out.string() + " is not empty; use another --out "
                                     "directory, or --force to replace riskplan's files in it");
      }
    }
  }
  fs::create_directories(out, error);
  if (error) throw std::runtime_error("cannot create " + out.string() + ": " + error.message());
  DirectoryLock out_lock(out);
  if (options.force) removeCampaignFiles(out);

  std::string made_by = options.command;
  if (made_by.empty()) {
    made_by = "riskplan campaign merge";
    for (const Input& input : inputs) made_by += " " + input.dir.string();
    made_by += " --out " + out.string();
  }
  writeFileAtomic(out / kMetaFile, metaJson(config, {}));
  writeFileAtomic(out / kConfigCopy, readFile(config.file));
  report.summary = writeCampaignResults(
      config, out, rows, steps, made_by,
      "by the " + std::to_string(inputs.size()) +
          " merged run(s), each on its own machine (their summary.md say with how many threads)",
      "");
  report.total = episodes * static_cast<int>(config.variants.size());
  for (const CampaignEpisodeRow& row : rows) report.errors += !row.error.empty();
  report.rows = std::move(rows);
  return report;
}

int campaignMergeCommand(const CampaignMergeCommandOptions& options, std::ostream& out,
                         std::ostream& err) {
  if (options.out_dir.empty()) {
    err << "riskplan campaign merge: --out DIR is required\n";
    return 2;
  }
  if (options.inputs.empty()) {
    err << "riskplan campaign merge: give the shard directories to merge\n";
    return 2;
  }
  CampaignMergeOptions merge;
  merge.inputs = options.inputs;
  merge.out_dir = options.out_dir;
  merge.force = options.force;
  merge.config_path = options.config_path;
  merge.command = "riskplan campaign merge";
  for (const std::string& input : options.inputs) merge.command += " " + input;
  merge.command += " --out " + options.out_dir;
  if (!options.config_path.empty()) merge.command += " --config " + options.config_path;
  CampaignMergeReport report;
  try {
    report = mergeCampaignShards(merge);
  } catch (const ScenarioError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const CampaignDirectoryError& e) {
    err << "riskplan campaign merge: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "riskplan campaign merge: " << e.what() << "\n";
    return 3;
  }
  if (options.plots) {
    const int status = plotCampaign(options.python, options.plot_script, options.out_dir,
                                    options.quiet, "riskplan campaign merge", err,
                                    options.plot_arguments);
    if (status != 0) return status;
  }
  if (report.errors) {
    err << "riskplan campaign merge: " << report.errors
        << " run(s) could not run; see the error column of " << options.out_dir
        << "/episodes.csv\n";
  }
  if (!options.quiet) {
    out << summaryMarkdown(report.config, report.summary);
    out << "merged " << report.shards.size() << " run(s) of " << report.config.episodes
        << " episodes (" << report.total << " runs); outputs in " << options.out_dir
        << " (summary.md, summary.csv, episodes.csv, steps.csv"
        << (options.plots ? ", figures/" : "") << ")\n";
  }
  return 0;
}

}  // namespace riskplan
