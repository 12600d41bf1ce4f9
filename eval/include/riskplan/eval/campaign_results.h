#pragma once
// What a campaign's rows add up to: per-variant summaries with Wilson intervals, paired
// comparisons with exact McNemar tests, summary.md and summary.csv.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/eval/campaign_config.h"
#include "riskplan/eval/campaign_episode.h"

namespace riskplan {

// The 95 % Wilson score interval of a rate of k in n (docs/campaigns.md#summary-per-variant):
// unlike the normal approximation it stays inside [0, 1] and does not shrink to a point at
// k = 0 or k = n (0 of 20 gives [0, 0.161]). NaN bounds for n = 0.
struct RateInterval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};
RateInterval wilsonInterval(int k, int n);

// One line saying what variant v plans with, from its scenario ("CVaR β=0.2, exact gradient").
std::string variantSetting(const CampaignConfig& config, std::size_t v);

struct VariantSummary {
  std::string variant;
  std::string planner;
  std::string setting;  // e.g. "CVaR β=0.2, exact gradient"
  int episodes = 0;
  int errors = 0;
  double success_rate = 0.0;
  double goal_rate = 0.0;
  double infeasible_rate = 0.0;  // missions ended by the infeasible verdict, of all episodes
  double time_limit_rate = 0.0;  // missions ended by the mission time limit, of all episodes
  double collision_rate = 0.0;
  double exceed_alpha_rate = 0.0;
  RateInterval success_interval, collision_interval, exceed_alpha_interval;  // 95 % Wilson
  double max_hazard_mean = 0.0;
  double max_hazard_p95 = 0.0;
  double integrated_hazard_mean = 0.0;
  int ratio_episodes = 0;  // episodes with a path-length ratio
  double length_ratio_mean = std::numeric_limits<double>::quiet_NaN();
  double length_ratio_median = std::numeric_limits<double>::quiet_NaN();
  double replans_mean = 0.0;
  // Pooled over every planning call of the variant's steps (replanned steps, step 0 included).
  double plan_time_median_ms = 0.0;
  double plan_time_p95_ms = 0.0;
};

// Fills path_length_ratio in rows (against the oracle's row of the same episode) and
// summarises them per variant, in the config's variant order; rows with an episode index
// ≥ config.episodes or an unknown variant are left out.
std::vector<VariantSummary> summarizeCampaign(const CampaignConfig& config,
                                              std::vector<CampaignEpisodeRow>& rows,
                                              const std::vector<CampaignStepRow>& steps);

std::string summaryMarkdown(const CampaignConfig& config,
                            const std::vector<VariantSummary>& summary);

// Paired comparison of every two variants over the episodes both ran (summary.md): in how
// many one succeeded and the other did not (and the exact two-sided McNemar p of that split),
// and the same for max g > α. Rows as summarizeCampaign leaves them.
std::string pairedMarkdown(const CampaignConfig& config,
                           const std::vector<CampaignEpisodeRow>& rows);

// Exact two-sided McNemar (sign) test of b discordant pairs one way against c the other:
// min(1, 2 P(X ≤ min(b, c))), X ~ Binomial(b + c, 1/2); 1 when b + c = 0.
double mcnemarExactP(int b, int c);
std::string summaryCsv(const std::vector<VariantSummary>& summary);

}  // namespace riskplan
