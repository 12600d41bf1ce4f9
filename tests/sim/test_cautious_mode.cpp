// Cautious mode (docs/math.md#cautious-mode), judged on the truth: the executed path's max g
// against α, the dense collision check, and the mission's verdict.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "riskplan/eval/campaign.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/scenario_runner.h"
#include "riskplan/sim/episode.h"

namespace riskplan {
namespace {

CampaignConfig shippedCampaign(const std::string& name) {
  return loadCampaign(std::string(RISKPLAN_SOURCE_DIR) + "/data/campaigns/" + name + ".yaml");
}

std::size_t variantIndex(const CampaignConfig& config, const std::string& name) {
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    if (config.variants[v].name == name) return v;
  }
  ADD_FAILURE() << "no variant " << name;
  return 0;
}

int fromEnvironment(const char* name, int fallback) {
  const char* text = std::getenv(name);
  return text ? std::max(1, std::atoi(text)) : fallback;
}

// The sanitizer build (.ci/run sets RISKPLAN_SANITIZED) runs 5-10x slower; there the episodes
// check memory and UB, not the statistics, so fewer of them are run.
bool sanitized() { return std::getenv("RISKPLAN_SANITIZED") != nullptr; }

struct Tally {
  int episodes = 0;
  int above_alpha = 0;
  int collisions = 0;
  int goals = 0;
  int infeasible = 0;
  void add(const EpisodeMetrics& m, double alpha) {
    ++episodes;
    above_alpha += m.max_true_hazard > alpha ? 1 : 0;
    collisions += m.collision_free ? 0 : 1;
    goals += m.goal_reached ? 1 : 0;
    infeasible += m.infeasible ? 1 : 0;
  }
  std::string line() const {
    return std::to_string(episodes) + " episodes: max g > alpha " + std::to_string(above_alpha) +
           ", collisions " + std::to_string(collisions) + ", goal " + std::to_string(goals) +
           ", infeasible verdict " + std::to_string(infeasible);
  }
};

// The well-specified case: 200 episodes of data/campaigns/prior_point.yaml, each hazard a fresh
// draw from the GP prior the belief uses (s_f² = 400, ℓ = 1, start and goal at g ≤ α/2).
// At every point the cautious robot plans through, r_β = CVaR_β ≤ α by the belief, so
// P(g > α) there is at most P(g > VaR_β) ≤ β. The bound tested: the fraction of episodes whose
// executed path exceeds α anywhere is at most β = 0.05 (10 of 200) — stricter than the per-point
// bound implies for a whole path (docs/math.md#cautious-mode says why it holds). Optimistic mode
// (the prior it needs to move, s_f² = 196) runs on the first episodes too: never fewer
// exceedances, fewer goals (docs/results.md has all 200).
TEST(CautiousMode, PriorDrawnHazardsStayUnderAlphaAtTheRiskLevel) {
  const CampaignConfig config = shippedCampaign("prior_point");
  const int episodes = fromEnvironment("RISKPLAN_CAUTIOUS_EPISODES", sanitized() ? 10 : 200);
  const int compared =
      std::min(episodes, fromEnvironment("RISKPLAN_OPTIMISTIC_EPISODES", sanitized() ? 1 : 10));
  const std::size_t cautious_variant = variantIndex(config, "cautious");
  const std::size_t optimistic_variant = variantIndex(config, "optimistic");
  std::vector<int> indices(episodes);
  for (int k = 0; k < episodes; ++k) indices[k] = k;
  const std::vector<EpisodeDraw> draws = drawEpisodes(config, indices);
  Tally cautious, cautious_compared, optimistic;
  int time_limits = 0;  // cautious missions that ended neither at the goal nor with the verdict
  for (int k = 0; k < episodes; ++k) {
    const Scenario episode = episodeScenario(config, draws[k]);
    const Scenario s = variantScenario(config, episode, cautious_variant);
    ASSERT_TRUE(s.risk.cautious);
    const EpisodeResult c = runScenario(s);
    cautious.add(c.metrics, s.risk.cost.alpha);
    if (!c.metrics.goal_reached && !c.metrics.infeasible) {
      ++time_limits;
      std::printf("cautious episode %d ended %s\n", k, c.metrics.verdict.c_str());
    }
    if (c.metrics.max_true_hazard > s.risk.cost.alpha) {
      std::printf("cautious episode %d: max g %.2f > alpha, verdict %s\n", k,
                  c.metrics.max_true_hazard, c.metrics.verdict.c_str());
    }
    if (k < compared) {
      cautious_compared.add(c.metrics, s.risk.cost.alpha);
      const EpisodeResult o = runScenario(variantScenario(config, episode, optimistic_variant));
      optimistic.add(o.metrics, s.risk.cost.alpha);
    }
  }
  std::printf("cautious:   %s\ncautious, first %d: %s\noptimistic, first %d: %s\n",
              cautious.line().c_str(), compared, cautious_compared.line().c_str(), compared,
              optimistic.line().c_str());
  EXPECT_EQ(cautious.collisions, 0);
  EXPECT_LE(cautious.above_alpha, static_cast<int>(std::floor(0.05 * episodes)));
  EXPECT_LE(cautious_compared.above_alpha, optimistic.above_alpha);
  EXPECT_GE(cautious_compared.goals, optimistic.goals);
  // The set stops growing toward the goal (the verdict) or the goal is reached; a slow creep
  // along a contour may still meet the mission's time limit, rarely.
  EXPECT_LE(time_limits, episodes / 100);
  EXPECT_GE(cautious.goals, static_cast<int>(0.9 * episodes));
}

// point_small episode 6, as the shipped optimistic mode runs it (its prior puts unexplored space
// just under α, so it counts as safe), meets a source's flank faster than it can brake and
// reaches g = 33.6 > α = 30. In cautious mode with a prior that makes unexplored space unsafe
// (s_f² = 400) the robot keeps inside what it can certify and reaches its goal under α (27.3),
// collision-free. (car_small episodes 5 and 12, then junction_car episode 7, served until the
// optimistic loop's own safeguards — the safety monitor, stopping on evidence, the evidence rule
// for the rest of the plan, the execution margin — kept it under α there too.)
TEST(CautiousMode, OptimisticExceedsAlphaWhereCautiousStaysUnder) {
  const CampaignConfig config = shippedCampaign("point_small");
  Scenario optimistic =
      variantScenario(config, episodeScenario(config, 6), variantIndex(config, "cvar"));
  ASSERT_FALSE(optimistic.risk.cautious);
  const EpisodeResult o = runScenario(optimistic);
  EXPECT_GT(o.metrics.max_true_hazard, optimistic.risk.cost.alpha);

  Scenario cautious = optimistic;
  cautious.risk.cautious = true;
  cautious.gp.hyperparameters.signal_variance = 400.0;
  checkScenarioValues(cautious);
  const EpisodeResult c = runScenario(cautious);
  EXPECT_LE(c.metrics.max_true_hazard, cautious.risk.cost.alpha);
  EXPECT_TRUE(c.metrics.collision_free);
  EXPECT_TRUE(c.metrics.goal_reached || c.metrics.infeasible) << c.metrics.verdict;
  // Every plan the robot followed ended at rest (inside the certified set of its step, which the
  // plan check held the whole plan to).
  for (const StepRecord& step : c.steps) {
    if (!followsPlan(step.status)) continue;
    ASSERT_TRUE(step.update.certified) << "step " << step.step;
    EXPECT_LE(step.executing.back().q_dot.head<2>().norm(), 1e-6) << "step " << step.step;
  }
}

// A goal inside a hazard above α on every side: the truth has no path under α to it. Cautious
// mode explores toward it, stops where nothing closer can be certified, and ends with the
// verdict — never above α on the truth.
TEST(CautiousMode, UnreachableGoalEndsWithTheVerdictUnderAlpha) {
  const CampaignConfig config = shippedCampaign("prior_point");
  Scenario s = variantScenario(config, config.base, variantIndex(config, "cautious"));
  s.hazard_prior_sample.reset();
  HazardSource ring;  // g = 150 at the goal, above α = 30 within ≈ 1.2 m of it
  ring.gain = 150.0;
  ring.centre = s.goal.position;
  ring.width_x = ring.width_y = 1.0;
  ring.orbit_radius = 0.0;
  s.hazard_sources = {ring};
  checkScenarioValues(s);
  const EpisodeResult r = runScenario(s);
  EXPECT_FALSE(r.metrics.goal_reached);
  EXPECT_TRUE(r.metrics.infeasible) << r.metrics.verdict;
  EXPECT_NE(r.metrics.verdict_reason.find("what the robot can certify"), std::string::npos)
      << r.metrics.verdict_reason;
  EXPECT_LE(r.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(r.metrics.collision_free);
  // It got close: the verdict is about the hazard, not about giving up at the start.
  EXPECT_LT(r.metrics.final_goal_distance_m, 2.5);
}

// Same scenario and seed, same run.
TEST(CautiousMode, RunsAreDeterministic) {
  const CampaignConfig config = shippedCampaign("prior_point");
  const Scenario s =
      variantScenario(config, episodeScenario(config, 3), variantIndex(config, "cautious"));
  const EpisodeResult a = runScenario(s);
  const EpisodeResult b = runScenario(s);
  EXPECT_EQ(a.metrics.max_true_hazard, b.metrics.max_true_hazard);
  EXPECT_EQ(a.metrics.path_length_m, b.metrics.path_length_m);
  EXPECT_EQ(a.metrics.verdict, b.metrics.verdict);
  ASSERT_EQ(a.executed.size(), b.executed.size());
  EXPECT_EQ(a.executed.back().q, b.executed.back().q);
}

}  // namespace
}  // namespace riskplan
