#pragma once
// What eval's source files share beyond the public headers (private to eval/src).

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "riskplan/eval/campaign.h"
#include "riskplan/eval/campaign_config.h"
#include "riskplan/eval/campaign_episode.h"

namespace riskplan::campaign_detail {

// runCampaignEpisode on an episode already drawn (runCampaign draws them all up front).
CampaignRun runDrawnEpisode(const CampaignConfig& config, const EpisodeDraw& draw,
                            std::size_t variant);

// The files of a campaign directory (docs/campaigns.md#output-directory).
inline constexpr const char* kEpisodesFile = "episodes.csv";
inline constexpr const char* kStepsFile = "steps.csv";
inline constexpr const char* kMetaFile = "campaign.json";
inline constexpr const char* kConfigCopy = "campaign.yaml";
inline constexpr const char* kSummaryMd = "summary.md";
inline constexpr const char* kSummaryCsv = "summary.csv";
inline constexpr const char* kFigures = "figures";
inline constexpr const char* kLockFile = "campaign.lock";
// Figures the plotter wrote, one relative path a line; --force removes these and nothing
// else of figures/.
inline constexpr const char* kFigureManifest = "figures_manifest.txt";

// An exclusive flock on dir/campaign.lock for as long as the object lives: a second
// campaign on the same directory is refused instead of running every episode twice.
// shared: a shared lock instead (merge reading a finished shard), refused while a campaign
// holds the exclusive one; a directory without campaign.lock is then not locked at all.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::filesystem::path& dir, bool shared = false);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock();

 private:
  int fd_ = -1;
};

std::string readFile(const std::filesystem::path& path);
// Writes text to path through a temporary file and a rename (never a half-written file).
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);

// Rows of episodes.csv / steps.csv (a missing file has none; a final line cut short is
// dropped; any other malformed line throws CampaignDirectoryError).
std::vector<CampaignEpisodeRow> readEpisodeRows(const std::filesystem::path& path);
std::vector<CampaignStepRow> readStepRows(const std::filesystem::path& path);

// campaign.json of config run as `shard` (a whole run: count 1 writes no "shard" key).
std::string metaJson(const CampaignConfig& config, const CampaignShard& shard);

// --force: removes riskplan's own files from dir (the list above and the figures of the
// manifest), nothing else.
void removeCampaignFiles(const std::filesystem::path& dir);

// Sorts rows and steps by (episode, variant order[, step]), fills the path-length ratios,
// summarises, and writes episodes.csv, steps.csv, summary.md and summary.csv into dir.
// made_by: the command for summary.md; timing_note: how the plan times were measured (ends
// the note's sentence); partial_note: a paragraph after the header ("" for a whole run).
std::vector<VariantSummary> writeCampaignResults(const CampaignConfig& config,
                                                 const std::filesystem::path& dir,
                                                 std::vector<CampaignEpisodeRow>& rows,
                                                 std::vector<CampaignStepRow>& steps,
                                                 const std::string& made_by,
                                                 const std::string& timing_note,
                                                 const std::string& partial_note);

// Runs apps/plot_campaign.py on dir (with `arguments` after it, e.g. --format svg), recording
// the figures it adds in the manifest. 0 on success, 3 (with one line on err naming the
// command) when the plotter failed.
int plotCampaign(const std::string& python, const std::string& script, const std::string& dir,
                 bool quiet, const std::string& who, std::ostream& err,
                 const std::vector<std::string>& arguments = {});

}  // namespace riskplan::campaign_detail
