// Campaign results: per-variant summaries, Wilson intervals, paired McNemar tests and the
// summary files (docs/campaigns.md#summary-per-variant).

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
#include "riskplan/eval/campaign_results.h"
#include "riskplan/sim/episode.h"

namespace riskplan {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double mean(const std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

std::string fixed(double value, int decimals) {
  return std::isfinite(value) ? formatFixed(value, decimals) : "–";
}

std::string percent(double rate) {
  if (!std::isfinite(rate)) return "–";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.0f %%", 100.0 * rate);
  return buffer;
}

// "15 % [5–36]": the rate and its 95 % interval, in percent.
std::string percentWithInterval(double rate, const RateInterval& interval) {
  if (!std::isfinite(rate) || !std::isfinite(interval.low)) return percent(rate);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.0f %% [%.0f–%.0f]", 100.0 * rate,
                100.0 * interval.low, 100.0 * interval.high);
  return buffer;
}

std::string csvNumber(double value) {
  return std::isfinite(value) ? formatSignificant(value, 6) : "";
}

std::string shortNumber(double value) {
  return formatSignificant(value, 6);
}

std::string metricName(RiskMetricKind kind) {
  switch (kind) {
    case RiskMetricKind::kExpectation:
      return "expectation";
    case RiskMetricKind::kValueAtRisk:
      return "VaR";
    case RiskMetricKind::kConditionalValueAtRisk:
      return "CVaR";
  }
  return "?";
}


}  // namespace

std::string variantSetting(const CampaignConfig& config, std::size_t v) {
  const Scenario s = variantScenario(config, config.base, v);
  const RiskCostParameters& c = s.risk.cost;
  // The mode and the belief's prior s_f² are part of the setting: cautious and optimistic
  // variants differ in both.
  const std::string risk =
      metricName(c.metric) +
      (c.metric == RiskMetricKind::kExpectation ? "" : " β=" + shortNumber(c.beta)) +
      (s.risk.cautious ? ", cautious" : "") + ", s_f²=" +
      shortNumber(s.gp.hyperparameters.signal_variance);
  switch (config.variants[v].kind) {
    case VariantKind::kOracle:
      return "batch plan on the true g, no replanning";
    case VariantKind::kIgpmp2:
      if (!s.risk.enabled) return "no risk factor";
      return risk + ", " +
             (c.gradient_form == RiskGradientForm::kExact ? "exact" : "conservative") + " gradient";
    case VariantKind::kHybrid:
      if (!s.risk.enabled) return "no risk factor (iGPMP2 alone)";
      return risk + ", global search: " + std::to_string(s.planner.hybrid.candidates) +
             " classes";
    case VariantKind::kBitStar:
      if (!s.risk.enabled) return "path length, no trigger";
      return "∫f ds, " + risk + ", trigger β′=" + shortNumber(s.planner.bitstar.trigger_beta) +
             ", " + std::to_string(s.planner.bitstar.max_iterations) + " iterations";
  }
  return "";
}

RateInterval wilsonInterval(int k, int n) {
  RateInterval interval;
  if (n <= 0) return interval;
  const double z = 1.959963984540054;  // the 97.5 % normal quantile
  const double p = static_cast<double>(k) / n;
  const double z2n = z * z / n;
  const double centre = (p + 0.5 * z2n) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + 0.25 * z2n / n) / (1.0 + z2n);
  interval.low = std::max(0.0, centre - half);
  interval.high = std::min(1.0, centre + half);
  return interval;
}

double mcnemarExactP(int b, int c) {
  const int n = b + c;
  if (n <= 0) return 1.0;
  // P(X ≤ m) by summing C(n, i) / 2ⁿ in logs, exact enough for campaign sizes.
  const int m = std::min(b, c);
  double tail = 0.0;
  for (int i = 0; i <= m; ++i) {
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

std::vector<VariantSummary> summarizeCampaign(const CampaignConfig& config,
                                              std::vector<CampaignEpisodeRow>& rows,
                                              const std::vector<CampaignStepRow>& steps) {
  const int oracle = config.oracleIndex();
  std::map<int, const CampaignEpisodeRow*> oracle_rows;
  if (oracle >= 0) {
    for (const CampaignEpisodeRow& row : rows) {
      if (row.variant == config.variants[oracle].name) oracle_rows[row.episode] = &row;
    }
  }
  for (CampaignEpisodeRow& row : rows) {
    row.path_length_ratio = std::numeric_limits<double>::quiet_NaN();
    const auto it = oracle_rows.find(row.episode);
    if (it == oracle_rows.end()) continue;
    const CampaignEpisodeRow& reference = *it->second;
    if (row.error.empty() && reference.error.empty() && row.goal_reached &&
        reference.goal_reached && reference.path_length_m > 0.0) {
      row.path_length_ratio = row.path_length_m / reference.path_length_m;
    }
  }

  std::vector<VariantSummary> summary;
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const CampaignVariant& variant = config.variants[v];
    VariantSummary s;
    s.variant = variant.name;
    s.planner = toString(variant.kind);
    s.setting = variantSetting(config, v);
    std::vector<double> max_hazard, integrated, ratio, replans;
    int success = 0, goal = 0, infeasible = 0, time_limit = 0, collision = 0, exceed = 0, ran = 0;
    for (const CampaignEpisodeRow& row : rows) {
      if (row.variant != variant.name || row.episode >= config.episodes) continue;
      ++s.episodes;
      if (!row.error.empty()) {
        ++s.errors;
        continue;
      }
      ++ran;
      success += row.success;
      goal += row.goal_reached;
      infeasible += row.verdict == "infeasible";
      time_limit += row.verdict == "time_limit";
      collision += !row.collision_free;
      exceed += row.exceeded_alpha;
      max_hazard.push_back(row.max_true_hazard);
      integrated.push_back(row.integrated_true_hazard);
      replans.push_back(row.replans);
      if (std::isfinite(row.path_length_ratio)) ratio.push_back(row.path_length_ratio);
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.success_rate = s.episodes ? static_cast<double>(success) / s.episodes : nan;
    s.goal_rate = s.episodes ? static_cast<double>(goal) / s.episodes : nan;
    s.infeasible_rate = s.episodes ? static_cast<double>(infeasible) / s.episodes : nan;
    s.time_limit_rate = s.episodes ? static_cast<double>(time_limit) / s.episodes : nan;
    s.collision_rate = ran ? static_cast<double>(collision) / ran : nan;
    s.exceed_alpha_rate = ran ? static_cast<double>(exceed) / ran : nan;
    s.success_interval = wilsonInterval(success, s.episodes);
    s.collision_interval = wilsonInterval(collision, ran);
    s.exceed_alpha_interval = wilsonInterval(exceed, ran);
    s.max_hazard_mean = mean(max_hazard);
    s.max_hazard_p95 = percentile(max_hazard, 0.95, kNan);
    s.integrated_hazard_mean = mean(integrated);
    s.ratio_episodes = static_cast<int>(ratio.size());
    s.length_ratio_mean = mean(ratio);
    s.length_ratio_median = percentile(ratio, 0.5, kNan);
    s.replans_mean = mean(replans);
    std::vector<double> plan_ms;
    for (const CampaignStepRow& step : steps) {
      if (step.variant == variant.name && step.replanned && step.episode < config.episodes) {
        plan_ms.push_back(step.planning_time_ms);
      }
    }
    s.plan_time_median_ms = percentile(plan_ms, 0.5, kNan);
    s.plan_time_p95_ms = percentile(plan_ms, 0.95, kNan);
    summary.push_back(s);
  }
  return summary;
}

std::string summaryMarkdown(const CampaignConfig& config,
                            const std::vector<VariantSummary>& summary) {
  std::ostringstream md;
  const int oracle = config.oracleIndex();
  md << "| variant | planner | setting | runs | success | goal | infeasible | time limit | "
        "collision | max g > α | max g mean | max g p95 | ∫g ds mean | length / oracle mean | "
        "median | replans | plan ms median | plan ms p95 |\n";
  md << "|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const VariantSummary& s : summary) {
    md << "| " << s.variant << " | " << s.planner << " | " << s.setting << " | " << s.episodes;
    if (s.errors) md << " (" << s.errors << " failed to run)";
    md << " | " << percentWithInterval(s.success_rate, s.success_interval) << " | "
       << percent(s.goal_rate) << " | " << percent(s.infeasible_rate) << " | "
       << percent(s.time_limit_rate) << " | "
       << percentWithInterval(s.collision_rate, s.collision_interval) << " | "
       << percentWithInterval(s.exceed_alpha_rate, s.exceed_alpha_interval) << " | "
       << fixed(s.max_hazard_mean, 1) << " | "
       << fixed(s.max_hazard_p95, 1) << " | " << fixed(s.integrated_hazard_mean, 1) << " | "
       << (oracle >= 0 ? fixed(s.length_ratio_mean, 3) : "–") << " | "
       << (oracle >= 0 ? fixed(s.length_ratio_median, 3) : "–") << " | " << fixed(s.replans_mean, 1)
       << " | " << fixed(s.plan_time_median_ms, 1) << " | " << fixed(s.plan_time_p95_ms, 1)
       << " |\n";
  }
  return md.str();
}

std::string pairedMarkdown(const CampaignConfig& config,
                           const std::vector<CampaignEpisodeRow>& rows) {
  // episode → variant index → row, for rows that ran.
  std::map<int, std::map<std::size_t, const CampaignEpisodeRow*>> by_episode;
  for (const CampaignEpisodeRow& row : rows) {
    if (!row.error.empty() || row.episode >= config.episodes) continue;
    for (std::size_t v = 0; v < config.variants.size(); ++v) {
      if (config.variants[v].name == row.variant) by_episode[row.episode][v] = &row;
    }
  }
  std::ostringstream md;
  md << "| A | B | episodes both ran | success: A not B | B not A | McNemar p | "
        "max g > α: A not B | B not A | McNemar p |\n";
  md << "|---|---|--:|--:|--:|--:|--:|--:|--:|\n";
  for (std::size_t a = 0; a < config.variants.size(); ++a) {
    for (std::size_t b = a + 1; b < config.variants.size(); ++b) {
      int both = 0, success_a = 0, success_b = 0, exceed_a = 0, exceed_b = 0;
      for (const auto& [episode, runs] : by_episode) {
        const auto ia = runs.find(a), ib = runs.find(b);
        if (ia == runs.end() || ib == runs.end()) continue;
        ++both;
        const CampaignEpisodeRow& ra = *ia->second;
        const CampaignEpisodeRow& rb = *ib->second;
        success_a += ra.success && !rb.success;
        success_b += rb.success && !ra.success;
        exceed_a += ra.exceeded_alpha && !rb.exceeded_alpha;
        exceed_b += rb.exceeded_alpha && !ra.exceeded_alpha;
      }
      md << "| " << config.variants[a].name << " | " << config.variants[b].name << " | " << both
         << " | " << success_a << " | " << success_b << " | "
         << fixed(mcnemarExactP(success_a, success_b), 3) << " | " << exceed_a << " | "
         << exceed_b << " | " << fixed(mcnemarExactP(exceed_a, exceed_b), 3) << " |\n";
    }
  }
  return md.str();
}

std::string summaryCsv(const std::vector<VariantSummary>& summary) {
  std::ostringstream csv;
  csv << "variant,planner,setting,episodes,errors,success_rate,goal_rate,infeasible_rate,"
         "time_limit_rate,collision_rate,"
         "exceed_alpha_rate,max_hazard_mean,max_hazard_p95,integrated_hazard_mean,"
         "ratio_episodes,length_ratio_mean,length_ratio_median,replans_mean,"
         "plan_time_median_ms,plan_time_p95_ms,success_low,success_high,collision_low,"
         "collision_high,exceed_alpha_low,exceed_alpha_high\n";
  for (const VariantSummary& s : summary) {
    std::string setting = s.setting;
    std::replace(setting.begin(), setting.end(), ',', ';');
    csv << s.variant << ',' << s.planner << ',' << setting << ',' << s.episodes << ',' << s.errors
        << ',' << csvNumber(s.success_rate) << ',' << csvNumber(s.goal_rate) << ','
        << csvNumber(s.infeasible_rate) << ',' << csvNumber(s.time_limit_rate) << ','
        << csvNumber(s.collision_rate) << ',' << csvNumber(s.exceed_alpha_rate) << ','
        << csvNumber(s.max_hazard_mean) << ',' << csvNumber(s.max_hazard_p95) << ','
        << csvNumber(s.integrated_hazard_mean) << ',' << s.ratio_episodes << ','
        << csvNumber(s.length_ratio_mean) << ',' << csvNumber(s.length_ratio_median) << ','
        << csvNumber(s.replans_mean) << ',' << csvNumber(s.plan_time_median_ms) << ','
        << csvNumber(s.plan_time_p95_ms);
    for (const RateInterval* interval :
         {&s.success_interval, &s.collision_interval, &s.exceed_alpha_interval}) {
      csv << ',' << csvNumber(interval->low) << ',' << csvNumber(interval->high);
    }
    csv << '\n';
  }
  return csv.str();
}

}  // namespace riskplan
