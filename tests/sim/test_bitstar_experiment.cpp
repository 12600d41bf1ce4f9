// The paper's experiment 1 in closed loop (runEpisode): risk-aware BIT* with event-triggered
// replanning reaches the goal without true hazard above α, with less exposure than a
// shortest-path run executed by the same runner. Metrics come from the true hazard along the
// executed path (measureExecutedPath), independent of the planner's belief.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <memory>

#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/sim/episode.h"
#include "test_bitstar_fixtures.h"

namespace riskplan {
namespace {

using namespace bitstar_test;

constexpr double kGoalTolerance = 0.25;  // m
// BIT* iterations per (re)plan. Enough for BIT* to improve well past its first solution (with
// 1000 it often still returns the direct edge through the hazard); the 10 s budget never binds,
// so the runs are reproducible.
constexpr int kIterationCap = 5000;

struct ExperimentRun {
  EpisodeResult result;
  int solves = 0;
};

ExperimentRun runExperiment(const HazardField& hazard, BitStarObjective objective,
                            std::uint32_t seed) {
  const World world = makeOpenWorld();
  const RobotModel robot = pointRobot();
  // s_f² = 196 rather than the paper's 400: with 400 the prior CVaR of unexplored space (41.3)
  // is above α = 30, so the safety supervisor lets the robot go nowhere it has not sensed.
  GpHyperparameters hyper = experimentHyperparameters();
  hyper.signal_variance = 196.0;
  auto gp = std::make_shared<GaussianProcess>(hyper);
  const RiskCost risk(gp, experimentRiskParameters());

  BitStarPlannerSettings settings;
  settings.objective = objective;
  settings.budget_s = 10.0;
  settings.max_iterations = kIterationCap;
  settings.sampler.seed = seed;
  // The baseline follows its first (straight) plan: replanning cannot change a shortest path.
  settings.event_trigger = objective == BitStarObjective::kRiskLineIntegral;
  if (settings.event_trigger) settings.integral.forbidden_above = kAlpha;
  BitStarPlanner planner(world, robot, risk, kGoal, settings);

  EpisodeSettings episode;
  episode.goal = kGoal;
  episode.goal_tolerance_m = kGoalTolerance;
  episode.sensor_noise_variance = kNoiseVariance;
  episode.seed = seed;
  episode.max_steps = 400;
  episode.supervisor.decision_period_s = settings.step_distance_m / settings.speed_mps;
  const RobotState start{0.0, kStart, Eigen::Vector2d::Zero()};
  // The supervisor holds the risk-aware run to α by the belief; the shortest-path baseline
  // is checked for collisions and kinematics only.
  PlanCheckSettings check_settings;
  check_settings.alpha = kAlpha;
  check_settings.risk_whole_plan = false;  // as data/scenarios/experiment1_bitstar.yaml
  const PlanCheck check(std::make_shared<const World>(world), robot, check_settings,
                        settings.event_trigger ? std::make_shared<const RiskCost>(risk) : nullptr);
  ExperimentRun run;
  run.result = runEpisode(world, robot, hazard, start, episode, gp, risk, kAlpha, planner, check);
  run.solves = planner.numSolves();
  return run;
}

void print(const char* label, const ExperimentRun& run) {
  const EpisodeMetrics& m = run.result.metrics;
  std::printf(
      "%s: goal %d, max g %.1f, ∫g ds %.1f, above α %.2f m, length %.2f m, steps %d, replans %d, "
      "triggers %d, failed %d, solves %d, replan ms median %.1f max %.1f\n",
      label, m.goal_reached, m.max_true_hazard, m.integrated_true_hazard, m.length_above_alpha_m,
      m.path_length_m, m.steps, m.replans, m.triggers, m.failed_replans, run.solves,
      m.planning_time_median_ms, m.planning_time_max_ms);
}

void expectSafeAndBetterThanShortestPath(const HazardField& hazard, std::uint32_t seed) {
  const ExperimentRun risk_aware = runExperiment(hazard, BitStarObjective::kRiskLineIntegral, seed);
  const ExperimentRun shortest = runExperiment(hazard, BitStarObjective::kPathLength, seed);
  print("risk-aware BIT*", risk_aware);
  print("shortest path  ", shortest);
  const EpisodeMetrics& m = risk_aware.result.metrics;
  const EpisodeMetrics& s = shortest.result.metrics;

  // The scene is a real test: the shortest path is exposed above α.
  ASSERT_TRUE(s.goal_reached);
  ASSERT_GT(s.max_true_hazard, kAlpha);

  EXPECT_TRUE(m.goal_reached);
  EXPECT_TRUE(m.collision_free);
  EXPECT_LE(m.max_true_hazard, kAlpha);
  EXPECT_EQ(m.length_above_alpha_m, 0.0);
  EXPECT_LT(m.max_true_hazard, s.max_true_hazard);
  EXPECT_LT(m.integrated_true_hazard, s.integrated_true_hazard);
  EXPECT_GT(m.triggers, 0);  // it had to learn the hazard on the way
  EXPECT_EQ(m.failed_replans, 0);
}

// Three seeds each (sampler and sensor noise), so a pass is not one lucky draw.
class BitStarExperimentOne : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(BitStarExperimentOne, TwoSourcesReachesGoalBelowAlpha) {
  expectSafeAndBetterThanShortestPath(experimentOneHazard(), GetParam());
}

TEST_P(BitStarExperimentOne, SourceHiddenOnTheStraightLine) {
  expectSafeAndBetterThanShortestPath(hiddenSourceHazard(), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Seeds, BitStarExperimentOne, ::testing::Values(1u, 2u, 3u));

}  // namespace
}  // namespace riskplan
