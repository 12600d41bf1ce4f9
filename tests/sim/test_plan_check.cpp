// The plan check and the safety supervisor, judged by independent checks on the truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/plan_check.h"
#include "riskplan/eval/campaign.h"
#include "riskplan/sim/episode.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

std::shared_ptr<const World> openWorld() {
  return std::make_shared<const World>(makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
}

// A straight car plan along +x at speed v with the given heading function of time.
std::vector<ReferenceSample> carPlan(double v, const std::function<double(double)>& heading,
                                     const std::function<double(double)>& heading_rate) {
  std::vector<ReferenceSample> plan;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.05 * i;
    Eigen::Vector3d q(1.0 + v * t, 5.0, heading(t));
    Eigen::Vector3d qd(v, 0.0, heading_rate(t));
    plan.push_back({t, q, qd});
  }
  return plan;
}

RobotModel car() { return RobotModel(RobotType::kCar, {BodySphere{0.2, Eigen::Vector2d(0.15, 0)}}); }

TEST(PlanCheck, AcceptsAStraightCarPlan) {
  const PlanCheck check(openWorld(), car(), PlanCheckSettings{}, nullptr);
  const PlanVerdict v = check.check(carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; }), 0.0, 0.3);
  EXPECT_TRUE(v.accepted) << v.reason;
}

TEST(PlanCheck, RejectsAHeadingThatWindsAlongAStraightStretch) {
  const PlanCheck check(openWorld(), car(), PlanCheckSettings{}, nullptr);
  // θ winds at 2 rad/s (under the 3 rad/s turn-rate limit) while the car drives straight.
  const PlanVerdict v = check.check(carPlan(0.8, [](double t) { return 2.0 * t; }, [](double) { return 2.0; }), 0.0, 0.3);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.failed, PlanTest::kKinematics);
}

TEST(PlanCheck, RejectsATurnOverTheTurnRateLimit) {
  PlanCheckSettings settings;
  settings.max_turn_rate_radps = 1.0;
  settings.max_slip_rad = 10.0;  // isolate the turn-rate test
  const PlanCheck check(openWorld(), car(), settings, nullptr);
  const PlanVerdict v = check.check(carPlan(0.8, [](double t) { return 2.0 * t; }, [](double) { return 2.0; }), 0.0, 0.3);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.failed, PlanTest::kKinematics);
  EXPECT_NE(v.reason.find("turn-rate"), std::string::npos) << v.reason;
}

TEST(PlanCheck, RejectsAPlanThatLeavesTheWorld) {
  const PlanCheck check(openWorld(), car(), PlanCheckSettings{}, nullptr);
  const PlanVerdict v = check.check(carPlan(2.5, [](double) { return 0.0; }, [](double) { return 0.0; }), 0.0, 0.3);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.failed, PlanTest::kCollision);
}

TEST(PlanCheck, RejectsAPlanIntoKnownDangerByTheBelief) {
  GpHyperparameters hyper{45.0, 1.0, 0.5};
  auto gp = std::make_shared<GaussianProcess>(hyper);
  for (double x = 5.0; x <= 5.5; x += 0.1) gp->addSample(Eigen::Vector2d(x, 5.0), 40.0);
  RiskCostParameters p;
  p.alpha = 10.0;
  p.beta = 0.2;
  auto risk = std::make_shared<const RiskCost>(gp, p);
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  const PlanCheck check(openWorld(), car(), settings, risk);
  const PlanVerdict v = check.check(carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; }), 0.0, 0.3);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.failed, PlanTest::kRiskRemaining);  // the next move is clear, the plan is not
  PlanCheckSettings execution_only = settings;
  execution_only.risk_whole_plan = false;
  const PlanCheck near(openWorld(), car(), execution_only, risk);
  EXPECT_TRUE(near.check(carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; }), 0.0, 0.3).accepted);
}

// Execution margin: readings of 0 up to the car at x = 1 and of 8.8 from 0.2 m ahead to 1.5 m,
// inside the next move and its stop. r_β there is under α = 10 but within one reading's noise
// of it (c_β σ_n = 0.99): held to α the move passes, held to α − δ it is refused for the
// execution span. The forecasts are off here, so only the margin decides.
TEST(PlanCheck, TheExecutionMarginRefusesAMoveWithinOneReadingsNoiseOfAlpha) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{45.0, 1.0, 0.5});
  for (int i = 0; i <= 10; ++i) gp->addSample(Eigen::Vector2d(0.1 * i, 5.0), 0.0);
  for (int i = 0; i <= 13; ++i) gp->addSample(Eigen::Vector2d(1.2 + 0.1 * i, 5.0), 8.8);
  RiskCostParameters p;
  p.alpha = 10.0;
  p.beta = 0.2;
  auto risk = std::make_shared<const RiskCost>(gp, p);
  double patch = 0.0;  // max r_β over the next move and its stop
  for (double x = 1.0; x <= 1.8; x += 0.01) patch = std::max(patch, risk->risk(Eigen::Vector2d(x, 5.0)));
  const double delta = risk->metric().value(0.0, std::sqrt(0.5));
  ASSERT_GT(patch, 10.0 - delta);
  ASSERT_LT(patch, 10.0);
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  settings.risk_whole_plan = false;
  settings.extrapolate_slope = false;
  const auto plan = carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; });
  const PlanVerdict at_alpha = PlanCheck(openWorld(), car(), settings, risk).check(plan, 0.0, 0.3);
  EXPECT_TRUE(at_alpha.accepted) << at_alpha.reason;
  settings.execution_margin = delta;
  const PlanVerdict with_margin =
      PlanCheck(openWorld(), car(), settings, risk).check(plan, 0.0, 0.3);
  EXPECT_FALSE(with_margin.accepted);
  EXPECT_EQ(with_margin.failed, PlanTest::kRiskExecution) << with_margin.reason;
  settings.execution_margin = -1.0;
  EXPECT_THROW(PlanCheck(openWorld(), car(), settings, risk), std::invalid_argument);
}

// Evidence further on: thirteen readings along y = 5 up to the plan's start at x = 1, flat but
// for the last three, and a car plan at 0.8 m/s on along +x. The GP's mean extrapolates the
// last readings past the data, and with the car campaigns' prior (s_f² = 45, r_β^prior = 9.39
// under α = 10) r_β rises above α about 2–3 m on, beyond the next move and its stop.
RiskCost edgeOfReadings(double signal_variance, double z1, double z2, double z3) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{signal_variance, 1.0, 0.5});
  for (int i = 0; i < 10; ++i) gp->addSample(Eigen::Vector2d(-0.2 + 0.1 * i, 5.0), 0.0);
  gp->addSample(Eigen::Vector2d(0.8, 5.0), z1);
  gp->addSample(Eigen::Vector2d(0.9, 5.0), z2);
  gp->addSample(Eigen::Vector2d(1.0, 5.0), z3);
  RiskCostParameters p;
  p.alpha = 10.0;
  p.beta = 0.2;
  return RiskCost(gp, p);
}

double maxRiskAlong(const RiskCost& belief, const std::vector<ReferenceSample>& plan, double from_t,
                    bool* with_evidence) {
  double worst = 0.0;
  *with_evidence = false;
  for (double t = from_t; t <= plan.back().t; t += 0.02) {
    const Eigen::Vector2d x = sampleReference(plan, t).q.head<2>();
    if (belief.risk(x) > 10.0 && evidenceOfHazard(belief.gp(), x)) *with_evidence = true;
    worst = std::max(worst, belief.risk(x));
  }
  return worst;
}

// Readings that are noise about zero (−0.5, 0.3, 1.0: the mean stays within 1.3 of its
// noise-only spread): r_β > α further on comes from the prior's variance and the wiggle, and
// the plan is not refused for it — unless the check is told to hold r_β itself to α. Readings
// that rise (1.0, 1.5, 2.0: the mean 2.1–3.7 spreads above zero) refuse it either way, and so does a prior above α
// (s_f² = 64, r_β^prior = 11.2), whose unexplored ground is unsafe by the belief.
TEST(PlanCheck, TheRestOfThePlanIsRefusedForHazardTheReadingsShowNotForANoiseWiggle) {
  const std::vector<ReferenceSample> plan =
      carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; });
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  settings.max_speed_mps = 1.5;
  PlanCheckSettings raw = settings;
  raw.remaining_needs_evidence = false;
  auto verdicts = [&](const RiskCost& belief) {
    const auto shared = std::make_shared<const RiskCost>(belief);
    return std::make_pair(PlanCheck(openWorld(), car(), settings, shared).check(plan, 0.0, 0.3),
                          PlanCheck(openWorld(), car(), raw, shared).check(plan, 0.0, 0.3));
  };
  bool evidence = false;

  const RiskCost wiggle = edgeOfReadings(45.0, -0.5, 0.3, 1.0);
  const double wiggle_peak = maxRiskAlong(wiggle, plan, 1.0, &evidence);
  ASSERT_GT(wiggle_peak, 10.0);
  ASSERT_FALSE(evidence);
  const auto [wiggle_verdict, wiggle_raw] = verdicts(wiggle);
  EXPECT_TRUE(wiggle_verdict.accepted) << wiggle_verdict.reason;
  EXPECT_EQ(wiggle_raw.failed, PlanTest::kRiskRemaining) << wiggle_raw.reason;
  EXPECT_LE(wiggle_verdict.max_risk_execution, 10.0);

  const RiskCost rise = edgeOfReadings(45.0, 1.0, 1.5, 2.0);
  ASSERT_GT(maxRiskAlong(rise, plan, 1.0, &evidence), 10.0);
  ASSERT_TRUE(evidence);
  const auto [rise_verdict, rise_raw] = verdicts(rise);
  EXPECT_EQ(rise_verdict.failed, PlanTest::kRiskRemaining) << rise_verdict.reason;
  EXPECT_EQ(rise_raw.failed, PlanTest::kRiskRemaining);

  const RiskCost cautious = edgeOfReadings(64.0, 0.0, 0.0, 0.0);
  ASSERT_GT(maxRiskAlong(cautious, plan, 1.0, &evidence), 10.0);
  ASSERT_FALSE(evidence);
  EXPECT_EQ(verdicts(cautious).first.failed, PlanTest::kRiskRemaining);
}

// The safety monitor's check: only the belief over the execution span, which is all a new
// reading can change about a plan that passed the full check. Known danger (readings of 40)
// from x = 5 on, a car plan at 0.8 m/s from x = 1 that also leaves the world at its end.
TEST(PlanCheck, TheExecutionRiskCheckSeesOnlyTheNextMoveAndItsStop) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{45.0, 1.0, 0.5});
  for (double x = 5.0; x <= 5.5; x += 0.1) gp->addSample(Eigen::Vector2d(x, 5.0), 40.0);
  RiskCostParameters p;
  p.alpha = 10.0;
  p.beta = 0.2;
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  const PlanCheck check(openWorld(), car(), settings, std::make_shared<const RiskCost>(gp, p));
  std::vector<ReferenceSample> plan =
      carPlan(0.8, [](double) { return 0.0; }, [](double) { return 0.0; });
  plan.push_back({plan.back().t + 1.0, Eigen::Vector3d(12.0, 5.0, 0.0), Eigen::Vector3d(0.8, 0, 0)});
  // From the start: the full check refuses the plan (it leaves the world), the execution
  // span (0.24 m, then 0.32 m of braking) is clear.
  EXPECT_EQ(check.check(plan, 0.0, 0.3).failed, PlanTest::kCollision);
  const PlanVerdict early = check.checkExecutionRisk(plan, 0.0, 0.3);
  EXPECT_TRUE(early.accepted) << early.reason;
  EXPECT_LT(early.execution_end_s, 1.5);
  // 3.5 s on (x = 3.8) the next move and its stop reach the readings' flank: refused for its
  // next move, with the same verdict the belief test of the full check gives on the same span.
  const PlanVerdict late = check.checkExecutionRisk(plan, 3.5, 3.8);
  EXPECT_EQ(late.failed, PlanTest::kRiskExecution) << late.reason;
  PlanCheckSettings belief_only = settings;
  belief_only.risk_whole_plan = false;
  std::vector<ReferenceSample> inside(plan.begin(), plan.end() - 1);
  const PlanCheck full(openWorld(), car(), belief_only, std::make_shared<const RiskCost>(gp, p));
  const PlanVerdict reference = full.check(inside, 3.5, 3.8);
  EXPECT_EQ(reference.failed, PlanTest::kRiskExecution);
  EXPECT_EQ(late.reason, reference.reason);
  EXPECT_DOUBLE_EQ(late.max_risk_execution, reference.max_risk_execution);
}

// A car driving along +x at v towards a plume g = A exp(−|x − c|²/(2w²)) steeper and higher
// than the car scenarios' prior expects (s_f² = 45, ℓ = 1, σ_n² = 0.5; CVaR β = 0.2, α = 10),
// its readings taken every 0.1 m up to the robot.
struct PlumeApproach {
  double v = 0.63, x0 = 2.0, gain = 100.0, width = 0.8;
  Eigen::Vector2d centre{2.0 + 2.0, 5.0};  // g(x₀) ≈ 4.4
  double truth(const Eigen::Vector2d& p) const {
    return gain * std::exp(-(p - centre).squaredNorm() / (2.0 * width * width));
  }
  std::shared_ptr<const RiskCost> belief() const {
    auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{45.0, 1.0, 0.5});
    for (double x = x0 - 1.5; x <= x0 + 1e-9; x += 0.1) {
      gp->addSample(Eigen::Vector2d(x, 5.0), truth(Eigen::Vector2d(x, 5.0)));
    }
    RiskCostParameters parameters;
    parameters.alpha = 10.0;
    parameters.beta = 0.2;
    return std::make_shared<const RiskCost>(gp, parameters);
  }
  std::vector<ReferenceSample> plan() const {
    std::vector<ReferenceSample> out;
    for (int i = 0; i <= 60; ++i) {
      const double t = 0.05 * i;
      out.push_back({t, Eigen::Vector3d(x0 + v * t, 5.0, 0.0), Eigen::Vector3d(v, 0.0, 0.0)});
    }
    return out;
  }
};

// Forecast bias: a point robot has climbed a plume of gain 120 under the shipped point prior
// (s_f² = 196, ℓ = 1: prior slopes of about 14 per metre, the plume's flank 60), its readings
// every 0.1 m up to where it stands, and now turns to ride the slope sideways (+y), where the
// slope forecast adds nothing. The GP's mean lags the readings (positive innovations) and so
// under-states the level it stands at. Swept over where it turns and how fast: with the bias
// every move whose braking point is above α on the truth is refused, and the robot still moves
// where the truth stays well under α. (Here the slope forecast alone already refuses the
// unsafe moves. point_small episode 30 was a closed-loop case where it did not, 32.1 without
// the bias; since the execution margin and the speed hinge at the nominal speed, none of
// point_small episodes 0–43 or office_point 0–19 exceeds α without the bias and not with it,
// monitor and stopping on evidence off as that test ran them.)
TEST(PlanCheck, WithTheForecastBiasMovesAlongASlopeStaySafeAndPossible) {
  const RobotModel point(RobotType::kPoint, {BodySphere{0.2, Eigen::Vector2d::Zero()}});
  const Eigen::Vector2d centre(6.0, 5.0);
  const auto truth = [&](const Eigen::Vector2d& p) {
    return 120.0 * std::exp(-(p - centre).squaredNorm() / (2.0 * 0.8 * 0.8));
  };
  PlanCheckSettings with_bias;
  with_bias.alpha = 30.0;
  with_bias.risk_whole_plan = false;
  with_bias.forecast_lag_m = 0.1;
  with_bias.forecast_bias_window = 10;
  int unsafe = 0, safe_passed_with = 0;
  for (double x0 = 3.5; x0 <= 5.2 + 1e-9; x0 += 0.05) {
    auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{196.0, 1.0, 0.5});
    for (double x = 1.0; x <= x0 + 1e-9; x += 0.1) {
      gp->addSample(Eigen::Vector2d(x, 5.0), truth(Eigen::Vector2d(x, 5.0)));
    }
    RiskCostParameters parameters;  // CVaR, β = 0.05
    parameters.alpha = 30.0;
    const auto risk = std::make_shared<const RiskCost>(gp, parameters);
    const PlanCheck biased(openWorld(), point, with_bias, risk);
    const Eigen::Vector2d start = gp->positions().back();
    for (const double v : {0.2, 0.4}) {
      std::vector<ReferenceSample> plan;
      for (int i = 0; i <= 40; ++i) {
        const double t = 0.05 * i;
        plan.push_back({t, Eigen::Vector2d(start + Eigen::Vector2d(0.0, v * t)), Eigen::Vector2d(0.0, v)});
      }
      const double decision = 0.24;
      const Eigen::Vector2d stop = start + Eigen::Vector2d(0.0, v * decision + biased.stoppingDistance(v));
      const double worst = std::max(truth(start), truth(stop));
      const bool passed_with = biased.check(plan, 0.0, decision).accepted;
      if (worst > with_bias.alpha) {
        ++unsafe;
        EXPECT_FALSE(passed_with) << "x0 " << start.x() << ", v " << v << ": g = " << worst;
      } else if (worst < 0.5 * with_bias.alpha) {
        safe_passed_with += passed_with;
      }
    }
  }
  EXPECT_GT(unsafe, 0);
  EXPECT_GT(safe_passed_with, 0);
}

// Stop on evidence: a car has read g = 0 every 0.1 m along y = 5 up to x₀ = 3 and drives on
// along +x into unread space, where the prior alone (r_β = 9.39 < α = 10) vouches for the field.
// Without the test every speed passes; with stop_evidence = 0.5 a move whose stopping point
// lies beyond the readings' reach is refused ("no evidence") while a slow one, which can halt
// inside it, passes, and so does a fast move back over the read line.
TEST(PlanCheck, StopOnEvidenceRefusesAStoppingPointTheReadingsDoNotReach) {
  PlumeApproach read;
  read.gain = 0.0;
  read.x0 = 3.0;
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  settings.risk_whole_plan = false;
  PlanCheckSettings with_evidence = settings;
  with_evidence.stop_evidence = 0.5;
  const std::shared_ptr<const RiskCost> risk = read.belief();
  const PlanCheck without(openWorld(), car(), settings, risk);
  const PlanCheck with(openWorld(), car(), with_evidence, risk);
  const double decision = 0.3;
  for (const double v : {0.4, 1.5}) {
    read.v = v;
    EXPECT_TRUE(without.check(read.plan(), 0.0, decision).accepted) << "v " << v;
  }
  read.v = 0.4;  // stops 0.2 m past the last reading
  const PlanVerdict slow = with.check(read.plan(), 0.0, decision);
  EXPECT_TRUE(slow.accepted) << slow.reason;
  read.v = 1.5;  // stops 1.6 m past it
  const PlanVerdict fast = with.check(read.plan(), 0.0, decision);
  EXPECT_FALSE(fast.accepted);
  EXPECT_EQ(fast.failed, PlanTest::kRiskExecution);
  EXPECT_NE(fast.reason.find("no evidence"), std::string::npos) << fast.reason;
  // Back over the read line at the same speed (heading π): its stopping point is read.
  std::vector<ReferenceSample> back;
  for (int i = 0; i <= 20; ++i) {  // 1.5 m back, ending on the first reading
    const double t = 0.05 * i;
    back.push_back({t, Eigen::Vector3d(read.x0 - 1.5 * t, 5.0, M_PI), Eigen::Vector3d(-1.5, 0.0, 0.0)});
  }
  const PlanVerdict over_read = with.check(back, 0.0, decision);
  EXPECT_TRUE(over_read.accepted) << over_read.reason;
}

// Growth forecast: a car drives along +x straight at a plume of gain 100 and width 0.8 (a
// source's tail, steeper and higher than the prior s_f² = 45 expects), its readings every 0.1 m
// up to where it stands. Swept over where it stands (g = 0.01 … 8) and its speed (up to the car
// scenarios' 1.5 m/s). The growth forecast only ever adds to the linear one; with a floor of
// α/10 it refuses a part of the moves that brake above α on the truth and that the linear
// forecast lets through (those that start from g ≳ α/10: from further down the rise is not in
// the data yet, and the prior's r_β, under α, is trusted), the shipped floor never lets more
// through than the linear forecast, and moves that stay well under α still pass.
TEST(PlanCheck, TheGrowthForecastRefusesMoreMovesThatBrakeAboveAlphaOnASteepTail) {
  PlumeApproach plume;
  PlanCheckSettings linear;
  linear.alpha = 10.0;
  linear.risk_whole_plan = false;
  linear.forecast_lag_m = 0.1;
  linear.forecast_bias_window = 10;
  PlanCheckSettings low_floor = linear;
  low_floor.growth_forecast_floor = 0.1;
  PlanCheckSettings shipped = linear;
  shipped.growth_forecast_floor = Scenario{}.risk.growth_forecast_floor;
  ASSERT_GT(shipped.growth_forecast_floor, 0.0);
  int unsafe = 0, passed_linear = 0, passed_low = 0, passed_shipped = 0, safe_passed_low = 0,
      safe_passed_shipped = 0;
  for (double x0 = 0.6; x0 <= 2.2 + 1e-9; x0 += 0.05) {
    plume.x0 = x0;
    const std::shared_ptr<const RiskCost> risk = plume.belief();
    const PlanCheck check_linear(openWorld(), car(), linear, risk);
    const PlanCheck check_low(openWorld(), car(), low_floor, risk);
    const PlanCheck check_shipped(openWorld(), car(), shipped, risk);
    for (const double v : {0.5, 1.0, 1.5}) {
      plume.v = v;
      const std::vector<ReferenceSample> plan = plume.plan();
      const double decision = 0.3;
      const double stop_x = x0 + v * decision + check_linear.stoppingDistance(v);
      const double worst = plume.truth(Eigen::Vector2d(stop_x, 5.0));
      const bool by_linear = check_linear.check(plan, 0.0, decision).accepted;
      const bool by_low = check_low.check(plan, 0.0, decision).accepted;
      const bool by_shipped = check_shipped.check(plan, 0.0, decision).accepted;
      EXPECT_TRUE(by_linear || (!by_low && !by_shipped)) << "x0 " << x0 << ", v " << v;
      if (worst > linear.alpha) {
        ++unsafe;
        passed_linear += by_linear;
        passed_low += by_low;
        passed_shipped += by_shipped;
      } else if (worst < 0.5 * linear.alpha) {
        safe_passed_low += by_low;
        safe_passed_shipped += by_shipped;
      }
    }
  }
  EXPECT_GT(unsafe, 0);
  EXPECT_GT(passed_linear, 0);  // the gap
  EXPECT_LT(passed_low, passed_linear);
  EXPECT_LE(passed_shipped, passed_linear);
  EXPECT_GT(safe_passed_low, 0);
  EXPECT_GT(safe_passed_shipped, 0);
}

// Episode `episode` of the shipped campaign `family`, its cvar variant (the first), cut at
// mission_time_limit_s (the supervisor cases below come from its replays).
Scenario campaignEpisode(const std::string& family, int episode, double mission_time_limit_s) {
  const CampaignConfig config = loadCampaign(std::string(RISKPLAN_SOURCE_DIR) +
                                             "/data/campaigns/" + family + ".yaml");
  Scenario s = variantScenario(config, episodeScenario(config, episode), 0);
  s.mission_time_limit_s = mission_time_limit_s;
  return s;
}

// The scenario's episode with or without the safety monitor (without: no re-check during a
// move, and the plan check's execution span runs to the next decision).
EpisodeResult runWithMonitor(const Scenario& s, bool monitor) {
  ScenarioSetup setup = setupScenario(s);
  if (!monitor) {
    setup.episode.supervisor.safety_monitor = false;
    PlanCheckSettings settings = setup.check->settings();
    settings.reaction_distance_m = 0.0;
    setup.check = std::make_shared<const PlanCheck>(setup.world, setup.robot, settings,
                                                    setup.check->risk());
  }
  return runEpisode(*setup.world, setup.robot, setup.hazard, setup.start, setup.episode, setup.gp,
                    *setup.risk, s.risk.cost.alpha, *setup.planner, *setup.check);
}

// office_point episode 3 (cvar): the direct corridor crosses the source, the robot brakes in
// front of it and retreats to its start, and no local repair finds the loop by the north
// corridor. The belief still has a route to the goal under α, so the supervisor follows it
// instead of ending the mission: the robot takes the loop and reaches the goal, under α on the
// truth (it used to end with the infeasible verdict after 8 m). Skipped under the sanitizers
// (a 40 s mission).
TEST(Supervisor, WhenTheRetreatIsExhaustedTheRobotTakesTheBeliefsRouteRoundTheLoop) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "a 40 s mission";
  const CampaignConfig config =
      loadCampaign(std::string(RISKPLAN_SOURCE_DIR) + "/data/campaigns/office_point.yaml");
  Scenario s = variantScenario(config, episodeScenario(config, 3), 0);
  // Four times the duration instead of the default three: since a stop brakes at
  // robot.max_deceleration to rest, the braking before the retreat takes 1.3 s instead of one
  // decision, and the default limit ended the loop 0.6 m short of the goal.
  s.mission_time_limit_s = 4.0 * s.duration_s;
  const EpisodeResult result = runScenario(s);
  EXPECT_EQ(result.metrics.verdict, "goal") << result.metrics.verdict_reason;
  EXPECT_TRUE(result.metrics.collision_free);
  EXPECT_LE(result.metrics.max_true_hazard, s.risk.cost.alpha);
  // The loop, not the corridor through the source: the path passed north of the rooms.
  double max_y = 0.0;
  for (const RobotState& state : result.executed) max_y = std::max(max_y, state.q[1]);
  EXPECT_GT(max_y, 8.4);
}

// office_car episode 0 (cvar): the car's accepted move ran into a plume whose rise the readings
// on the way showed, but the supervisor only looked again at the move's end, when braking could
// no longer stop short of α (true max g 10.1). The safety monitor re-checks at every reading,
// ends the move there and the car brakes in time (7.7). Cut at 12 s. (detour_car episode 11 and
// office_car episode 6 served until the rest of the plan needed evidence to refuse it and the
// execution span got its margin: their cars now stay under α without the monitor.)
TEST(Supervisor, TheSafetyMonitorBrakesAtTheReadingThatShowsTheRise) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "two car missions";
  Scenario s = campaignEpisode("office_car", 0, 12.0);
  s.risk.stop_evidence = 0.0;  // the monitor alone (stop_evidence slows this car enough itself)
  const EpisodeResult without = runWithMonitor(s, false);
  const EpisodeResult with = runWithMonitor(s, true);
  EXPECT_GT(without.metrics.max_true_hazard, s.risk.cost.alpha);  // the case
  EXPECT_EQ(without.metrics.interrupts, 0);
  EXPECT_GT(with.metrics.interrupts, 0);
  EXPECT_LE(with.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(with.metrics.collision_free);
}

// office_car episode 0 (cvar): in the corridor nothing passes and the car stops; the
// braking takes longer than one decision period. (Episodes 1 and 9 showed it first; their cars
// no longer brake there.) The supervisor used to decide "hold" at the next decision with the
// car still moving: a reference at rest, which the tracker followed by stopping at once, far
// harder than robot.max_deceleration — a stop the robot cannot make, and one that ended short
// of where the real brake would have taken it. Now it brakes on; the speed falls no faster
// than a_brake and every hold or retreat starts at rest.
// The same episode with the planning knee at 9.70 (half-way to the prior) takes another route
// into a stop that exercised two more ways to brake too hard: the braking reference restarted
// at each decision with its first chord, robot to the plan's next sample millimetres ahead, tens
// of degrees off the heading (the car's speed fell 0.37 → 0.29 m/s in 10 ms), and a hold from
// a robot at rest by the 0.1 m/s tolerance stopped it at once (0.05 m/s in 10 ms).
void expectBrakingWithinTheRobotsDeceleration(const Scenario& s) {
  const EpisodeResult result = runScenario(s);
  const double a_brake = s.robot.max_deceleration_mps2;
  int braking_on = 0;  // decisions that continue a stop begun earlier
  for (std::size_t k = 1; k < result.steps.size(); ++k) {
    const StepRecord& step = result.steps[k];
    const double speed = step.state.q_dot.head<2>().norm();
    if (step.status == StepStatus::kHolding || step.status == StepStatus::kRetreating) {
      EXPECT_LE(speed, EpisodeSettings{}.goal_speed_tolerance_mps)
          << toString(step.status) << " at t = " << step.state.t << " s while moving";
    }
    braking_on += step.status == StepStatus::kStopped &&
                  result.steps[k - 1].status == StepStatus::kStopped;
  }
  EXPECT_GT(braking_on, 0);  // the case: a stop longer than one decision period
  // The executed speed between consecutive states while the robot stops or holds.
  std::size_t next = 0;
  for (std::size_t i = 1; i < result.executed.size(); ++i) {
    const RobotState& a = result.executed[i - 1];
    const RobotState& b = result.executed[i];
    while (next + 1 < result.steps.size() && result.steps[next + 1].state.t < b.t - 1e-9) ++next;
    const StepStatus status = result.steps[next].status;
    if (status != StepStatus::kStopped && status != StepStatus::kHolding) continue;
    const double drop = a.q_dot.head<2>().norm() - b.q_dot.head<2>().norm();
    // 1.25: the tracker's feedback on its lag adds a little at the start of a brake.
    EXPECT_LE(drop, 1.25 * a_brake * (b.t - a.t) + 1e-6) << "at t = " << b.t << " s";
  }
  EXPECT_TRUE(result.metrics.collision_free);
}

TEST(Supervisor, AStopBrakesWithinTheRobotsDecelerationUntilAtRest) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "two 8 s car missions";
  Scenario s = campaignEpisode("office_car", 0, 8.0);
  expectBrakingWithinTheRobotsDeceleration(s);
  s.risk.alpha_plan = 9.70;
  expectBrakingWithinTheRobotsDeceleration(s);
}

// detour_car episode 7 (cvar), with the rest of the plan held to r_β itself
// (PlanCheckSettings::remaining_needs_evidence false, as before that rule): refused plans stop
// the car in the corridor and it retreats all the way back to its start. At the start nothing
// is left of the executed path to back over, and the retreat used to hand the car a
// zero-length reference at every decision — "retreating" on the spot (27 decisions, 8.6 s, in
// episode 0 of the loop before) until the stall rule fired. Now the retreat ends there and the
// supervisor goes on (the belief's route). Cut at 20 s; skipped under the sanitizers (repairs
// of 0.2-0.5 s each decision). (office_car episode 11 served until plans kept their kinematics
// between support states: no office car retreats now.)
TEST(Supervisor, ARetreatThatReachesTheStartEndsInsteadOfStandingStill) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "a 20 s car mission";
  const Scenario s = campaignEpisode("detour_car", 7, 20.0);
  ScenarioSetup setup = setupScenario(s);
  PlanCheckSettings raw = setup.check->settings();
  raw.remaining_needs_evidence = false;
  setup.check = std::make_shared<const PlanCheck>(setup.world, setup.robot, raw, setup.check->risk());
  const EpisodeResult result = runEpisode(*setup.world, setup.robot, setup.hazard, setup.start,
                                          setup.episode, setup.gp, *setup.risk,
                                          s.risk.cost.alpha, *setup.planner, *setup.check);
  int retreating = 0;
  int standing = 0;
  for (std::size_t k = 1; k < result.steps.size(); ++k) {
    if (result.steps[k].status != StepStatus::kRetreating) continue;
    ++retreating;
    const double moved = (result.steps[k].state.q.head<2>() -
                          result.steps[k - 1].state.q.head<2>()).norm();
    standing += result.steps[k - 1].status == StepStatus::kRetreating && moved < 1e-3;
  }
  EXPECT_GT(retreating, 0);  // the case still retreats
  EXPECT_LE(standing, 1) << "of " << retreating << " retreating decisions";
  EXPECT_TRUE(result.metrics.collision_free);
  EXPECT_LE(result.metrics.max_true_hazard, s.risk.cost.alpha);
}

// office_car episode 0 (cvar): 2 m from the start, the corridor's plan was refused for a point
// 1.5 m ahead where r_β = 10.006 > α = 10 — the edge of the readings, where noise around g = 0
// nudged the mean up under a prior risk of 9.39 — and no repair passed, so the car braked,
// held and retreated to its start (at 7 s it stood at x = 1.9). The rest of the plan is now
// refused only for a mean the readings vouch for (docs/math.md#plan-check, "Evidence further
// on"): the car never stops, and by 5 s it is more than 3 m down the corridor, under α on the
// truth. (Since plans keep their kinematics between support states and the nominal speed, the
// car is at the source's flank by 6 s, where the readings do vouch for the refusal.)
TEST(Supervisor, APlanIsNotRefusedForTheEdgeOfTheReadingsInUnreadGround) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "a 7 s car mission";
  const Scenario s = campaignEpisode("office_car", 0, 5.0);
  const EpisodeResult result = runScenario(s);
  for (const StepRecord& step : result.steps) {
    EXPECT_NE(step.rejected_by, PlanTest::kRiskRemaining) << "step " << step.step << ": "
                                                           << step.rejection;
    EXPECT_TRUE(followsPlan(step.status)) << "step " << step.step << ": " << toString(step.status)
                                          << " (" << step.update.note << ")";
  }
  EXPECT_GT(result.executed.back().q[0] - s.start.position.x(), 3.0);
  EXPECT_TRUE(result.metrics.collision_free);
  EXPECT_LE(result.metrics.max_true_hazard, s.risk.cost.alpha);
}

// office_point episode 4 (cvar): the corridor's plan is refused for r_β = 30.7 > α = 30 0.8 m
// ahead, where the readings already show the source's flank (g = 0.8 at the robot, 1.4 a move
// later). Stopping short of such a point at full speed let the robot climb to g = 32.9 before
// the next move's check refused it. Its mean sits 4.7 noise-only deviations above zero —
// evidence, so the rest of the plan is refused for it (docs/math.md#plan-check, "Evidence
// further on") — and the robot brakes at once and stays under α. Cut at 10 s, 2 s after the
// approach.
TEST(Supervisor, APlanRefusedForAFlankTheReadingsShowIsNotFollowedTowardsIt) {
  if (std::getenv("RISKPLAN_SANITIZED") != nullptr) GTEST_SKIP() << "a 10 s mission";
  const Scenario s = campaignEpisode("office_point", 4, 10.0);
  const EpisodeResult result = runScenario(s);
  EXPECT_LE(result.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(result.metrics.collision_free);
  EXPECT_GT(result.metrics.stopped, 0);  // the case: it braked in front of the flank
}

TEST(Supervisor, ASlowedPlanKeepsItsPathAndShrinksTheNextMoveUntilItPasses) {
  const PlumeApproach approach;
  const std::vector<ReferenceSample> plan = approach.plan();
  const std::vector<ReferenceSample> half = slowedReference(plan, 0.5, 0.5);
  ASSERT_GE(half.size(), 2u);
  EXPECT_NEAR(half.front().t, 0.5, 1e-12);
  EXPECT_NEAR(half.front().q[0], approach.x0 + approach.v * 0.5, 1e-12);  // interpolated at t0
  EXPECT_NEAR(half.back().t, 0.5 + (plan.back().t - 0.5) / 0.5, 1e-12);
  EXPECT_NEAR(half.back().q[0], plan.back().q[0], 1e-12);  // the same path, end included
  EXPECT_NEAR(half[3].q_dot[0], 0.5 * approach.v, 1e-12);

  PlanCheckSettings settings;
  settings.alpha = 10.0;
  settings.risk_whole_plan = false;
  settings.forecast_lag_m = 0.1;
  const PlanCheck check(openWorld(), car(), settings, approach.belief());
  const double decision = 0.3;
  const PlanVerdict full = check.check(plan, 0.0, decision);
  EXPECT_FALSE(full.accepted);
  EXPECT_EQ(full.failed, PlanTest::kRiskExecution) << full.reason;
  const std::vector<ReferenceSample> slow = slowedReference(plan, 0.0, 0.5);
  const PlanVerdict slowed = check.check(slow, 0.0, decision);
  EXPECT_TRUE(slowed.accepted) << slowed.reason;
  // On the truth: at full speed the robot braking at the decision stops above α (the refusal
  // was right); slowed, it stops under α.
  const double full_stop_x =
      approach.x0 + approach.v * decision + check.stoppingDistance(approach.v);
  EXPECT_GT(approach.truth(Eigen::Vector2d(full_stop_x, 5.0)), settings.alpha);
  const double stop_x =
      approach.x0 + 0.5 * approach.v * decision + check.stoppingDistance(0.5 * approach.v);
  EXPECT_LT(approach.truth(Eigen::Vector2d(stop_x, 5.0)), settings.alpha);
}

// The cut short of a point further on (stopShortReference; the supervisor cuts short of a
// kinematic flaw, a point above α is the easiest to place): a car plan at 1.5 m/s along +x
// whose next move and its stop are safe but which reaches known danger 3 m on (one reading of
// 40 at x = 6.5 under a prior of s_f² = 25, prior r_β = 7: r_β > α = 10 within about 2.2 m of
// it). The whole-plan check refuses it for its remaining part; cut to stop short of the first
// point above α, it passes: the next move is the plan's own, the braking is within a_brake,
// it ends at rest before that point, and on the belief nothing it visits is above α.
TEST(Supervisor, APlanCutShortOfAPointFurtherOnKeepsItsNextMoveAndStopsBeforeIt) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{25.0, 1.0, 0.5});
  gp->addSample(Eigen::Vector2d(6.5, 5.0), 40.0);
  RiskCostParameters parameters;
  parameters.alpha = 10.0;
  parameters.beta = 0.2;
  const auto belief = std::make_shared<const RiskCost>(gp, parameters);
  PlanCheckSettings settings;
  settings.alpha = 10.0;
  settings.max_speed_mps = 1.5;
  const PlanCheck check(openWorld(), car(), settings, belief);
  const std::vector<ReferenceSample> plan =
      carPlan(1.5, [](double) { return 0.0; }, [](double) { return 0.0; });
  const RobotState now{0.0, plan.front().q, plan.front().q_dot};
  const double decision = 0.3;
  const PlanVerdict refused = check.check(plan, now.t, decision);
  ASSERT_EQ(refused.failed, PlanTest::kRiskRemaining) << refused.reason;
  ASSERT_TRUE(std::isfinite(refused.failed_at_s));
  const Eigen::Vector2d fail_point = sampleReference(plan, refused.failed_at_s).q.head<2>();
  EXPECT_GT(belief->risk(fail_point), settings.alpha);

  const double a = settings.brake_deceleration_mps2;
  const std::vector<ReferenceSample> cut =
      stopShortReference(plan, now, refused.failed_at_s, a, settings.risk_spacing_m);
  ASSERT_GE(cut.size(), 2u);
  const PlanVerdict verdict = check.check(cut, now.t, decision);
  EXPECT_TRUE(verdict.accepted) << verdict.reason;
  // The next move is the plan's own.
  for (double t = 0.0; t <= decision + 1e-9; t += 0.05) {
    EXPECT_NEAR((sampleReference(cut, t).q - sampleReference(plan, t).q).norm(), 0.0, 1e-9)
        << "t = " << t;
  }
  // At rest, at least the margin short of the point above α, braking within a_brake.
  EXPECT_NEAR(cut.back().q_dot.norm(), 0.0, 1e-12);
  EXPECT_LE(cut.back().q[0], fail_point.x() - settings.risk_spacing_m + 1e-9);
  EXPECT_GT(cut.back().q[0], now.q[0] + 1.0);  // and it still goes somewhere
  for (std::size_t k = 1; k < cut.size(); ++k) {
    const double drop = cut[k - 1].q_dot.head<2>().norm() - cut[k].q_dot.head<2>().norm();
    EXPECT_LE(drop, a * (cut[k].t - cut[k - 1].t) + 1e-9) << "at t = " << cut[k].t;
  }
  for (double t = cut.front().t; t <= cut.back().t; t += 0.02) {
    EXPECT_LE(belief->risk(sampleReference(cut, t).q.head<2>()), settings.alpha) << "t = " << t;
  }
  // Where even braking from the robot's state passes the point, there is nothing to follow.
  const RobotState late{2.0, sampleReference(plan, 2.0).q, sampleReference(plan, 2.0).q_dot};
  EXPECT_TRUE(stopShortReference(plan, late, refused.failed_at_s, a, settings.risk_spacing_m).empty());
}

// The belief of one reading z at `at` under the prior of the shipped point scenarios
// (s_f² = 196, ℓ = 1, σ_n² = 0.5; CVaR β = 0.05, α = 30: prior risk 28.9).
RiskCost oneReadingBelief(const Eigen::Vector2d& at, double z) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{196.0, 1.0, 0.5});
  gp->addSample(at, z);
  return RiskCost(gp, RiskCostParameters{});
}

TEST(BeliefRoute, WithoutDataTheRouteRunsToTheGoal) {
  const World world = *openWorld();
  const RiskCost belief = oneReadingBelief(Eigen::Vector2d(5.0, 9.0), 0.0);
  const BeliefRoute route = beliefRoute(world, belief, 30.0, 0.2, Eigen::Vector2d(1, 1),
                                        Eigen::Vector2d(9, 1), SupervisorSettings{});
  ASSERT_EQ(route.kind, BeliefRoute::Kind::kToGoal) << route.reason;
  EXPECT_NEAR((route.waypoints.back() - Eigen::Vector2d(9, 1)).norm(), 0.0, 1e-9);
}

// One reading of 13 raises the mean about it faster than it lowers σ: a ring with r_β > α
// closes around the robot (math.md#exploring-the-safe-set). The route explores toward the
// ring's edge, short of it, inside the safe set, never farther than explore_step_m.
TEST(BeliefRoute, ARingOfUncertaintyIsExploredNotDeclaredInfeasible) {
  const World world = *openWorld();
  const Eigen::Vector2d start(5.0, 5.0);
  const RiskCost belief = oneReadingBelief(start, 13.0);
  ASSERT_GT(belief.risk(start + Eigen::Vector2d(1.0, 0.0)), 30.0);  // the ring
  const SupervisorSettings settings;
  const BeliefRoute route =
      beliefRoute(world, belief, 30.0, 0.2, start, Eigen::Vector2d(9, 5), settings);
  ASSERT_EQ(route.kind, BeliefRoute::Kind::kExplore) << route.reason;
  double length = 0.0;
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    length += (route.waypoints[i] - route.waypoints[i - 1]).norm();
    for (double f = 0.0; f <= 1.0; f += 0.05) {
      const Eigen::Vector2d p = route.waypoints[i - 1] + f * (route.waypoints[i] - route.waypoints[i - 1]);
      EXPECT_LE(belief.risk(p), 30.0) << p.transpose();
    }
  }
  EXPECT_GE(length, settings.explore_min_m);
  EXPECT_LE(length, settings.explore_step_m + 1e-9);
  EXPECT_GT(route.waypoints.back().x(), start.x());  // toward the goal
}

// Readings of 60 across the whole world: no sample can make that wall safe, so the route
// reports no progress (the infeasible verdict) instead of exploring into it.
TEST(BeliefRoute, KnownDangerAcrossEveryRouteEndsTheMission) {
  const World world = *openWorld();
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{196.0, 1.0, 0.5});
  for (double y = 0.0; y <= 10.0; y += 0.2) gp->addSample(Eigen::Vector2d(5.0, y), 60.0);
  const RiskCost belief(gp, RiskCostParameters{});
  const BeliefRoute route = beliefRoute(world, belief, 30.0, 0.2, Eigen::Vector2d(1, 5),
                                        Eigen::Vector2d(9, 5), SupervisorSettings{});
  EXPECT_EQ(route.kind, BeliefRoute::Kind::kNoProgress);
  EXPECT_NE(route.reason.find("known danger"), std::string::npos) << route.reason;
}

Scenario loadShipped(const std::string& name) {
  return loadScenario(std::string(RISKPLAN_SOURCE_DIR) + "/data/scenarios/" + name + ".yaml");
}

// source_on_line with start, goal and one fixed source (orbit radius 0) replaced.
Scenario oneSourceScenario(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                           HazardSource source) {
  Scenario s = loadShipped("source_on_line");
  s.start.position = start;
  s.goal.position = goal;
  source.orbit_radius = 0.0;
  s.hazard_sources = {source};
  return s;
}

// The world's edge is a wall: with the goal beyond a source near the lower edge the avoiding
// plan stays inside the world and under α on the truth.
TEST(Supervisor, OpenWorldAvoidingPlanStaysInsideAndUnderAlpha) {
  HazardSource source;
  source.centre = Eigen::Vector2d(5.0, 0.6);
  const Scenario s = oneSourceScenario(Eigen::Vector2d(1.0, 0.8), Eigen::Vector2d(9.0, 0.8), source);
  const EpisodeResult r = runScenario(s);
  EXPECT_TRUE(r.metrics.collision_free);
  EXPECT_LE(r.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(r.metrics.goal_reached || r.metrics.infeasible) << r.metrics.verdict;
  for (const RobotState& x : r.executed) {
    EXPECT_TRUE(s.world.bounds.contains(x.q.head<2>()));
  }
}

// A replan budget no solve can meet: every replan returns its warm start and every repair
// finds the budget spent, so the supervisor alone keeps the robot safe. It never exceeds α on
// the truth nor collides, and the run ends at the goal or with a verdict (never hangs).
TEST(Supervisor, AReplanBudgetThatAlwaysRunsOutLeavesTheRobotSafe) {
  HazardSource source;
  source.centre = Eigen::Vector2d(5.0, 0.6);
  Scenario s = oneSourceScenario(Eigen::Vector2d(1.0, 0.8), Eigen::Vector2d(9.0, 0.8), source);
  s.planner.igpmp2.replan_budget_s = 1e-9;
  const EpisodeResult r = runScenario(s);
  EXPECT_TRUE(r.metrics.collision_free);
  EXPECT_LE(r.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(r.metrics.goal_reached || r.metrics.infeasible || r.metrics.verdict == "time_limit")
      << r.metrics.verdict;
  int ran_out = 0;
  for (const StepRecord& step : r.steps) ran_out += step.update.note.find("replan budget") != std::string::npos;
  EXPECT_GT(ran_out, 0);
}

// A goal enclosed by a ring of hazard the robot has to learn: it must never exceed α on the
// truth, and it ends either at the goal-less infeasible verdict or at the time limit, never by
// driving through.
TEST(Supervisor, NoPathUnderAlphaEndsWithTheInfeasibleVerdictAndStaysSafe) {
  Scenario s = loadShipped("source_on_line");
  s.hazard_sources.clear();
  for (int k = 0; k < 12; ++k) {
    HazardSource source;
    const double a = 2.0 * M_PI * k / 12.0;
    source.centre = Eigen::Vector2d(7.5 + 1.6 * std::cos(a), 7.5 + 1.6 * std::sin(a));
    source.orbit_radius = 0.0;
    source.gain = 100.0;
    s.hazard_sources.push_back(source);
  }
  s.goal.position = Eigen::Vector2d(7.5, 7.5);
  s.mission_time_limit_s = 60.0;
  const EpisodeResult r = runScenario(s);
  EXPECT_FALSE(r.metrics.goal_reached);
  EXPECT_LE(r.metrics.max_true_hazard, s.risk.cost.alpha);
  EXPECT_TRUE(r.metrics.collision_free);
  EXPECT_TRUE(r.metrics.infeasible) << r.metrics.verdict;
}

// A robot that starts next to a source: its first reading (g = 13) closes a ring of
// r_β > α around it by the belief. It explores out of the ring — away from the source, where
// the truth falls — and reaches the goal with the true hazard under α.
TEST(Supervisor, ARobotInsideARingOfUncertaintyExploresOutAndReachesTheGoal) {
  HazardSource source;
  source.gain = 60.0;
  source.width_x = source.width_y = 1.2;
  source.centre = Eigen::Vector2d(1.0, 1.0 + 1.2 * std::sqrt(std::log(60.0 / 13.0)));  // g = 13
  const Scenario s = oneSourceScenario(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(9.0, 1.0), source);
  const EpisodeResult r = runScenario(s);
  EXPECT_TRUE(r.metrics.goal_reached) << r.metrics.verdict << ": " << r.metrics.verdict_reason;
  EXPECT_TRUE(std::any_of(r.steps.begin(), r.steps.end(), [](const StepRecord& step) {
    return step.status == StepStatus::kExploring;
  }));
  EXPECT_TRUE(r.metrics.collision_free);
  EXPECT_LE(r.metrics.max_true_hazard, s.risk.cost.alpha);
}

// Independently of the plan check's own record: for every step after which the robot followed
// a plan, the GP is rebuilt from the readings taken up to that step, and every executed state
// until the next step must have r_β ≤ max(α, r_β where the robot stood) by that belief (a small
// allowance for tracking off the checked plan).
void expectExecutedUnderAlphaByTheBeliefOfItsStep(const Scenario& s, const EpisodeResult& r,
                                                  const std::string& name) {
  ASSERT_EQ(s.gp.fit_period, 0) << name << ": the rebuilt belief needs fixed hyperparameters";
  const double alpha = s.risk.cost.alpha;
  const double allowance = 0.01 * alpha;
  std::size_t next_state = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const StepRecord& step = r.steps[k];
    const double t_end = k + 1 < r.steps.size() ? r.steps[k + 1].state.t : r.executed.back().t;
    while (next_state < r.executed.size() && r.executed[next_state].t < step.state.t - 1e-9) {
      ++next_state;
    }
    if (!followsPlan(step.status)) continue;
    auto gp = std::make_shared<GaussianProcess>(s.gp.hyperparameters);
    for (std::size_t i = 0; i < step.num_samples; ++i) gp->addSample(r.samples[i].position, r.samples[i].value);
    const RiskCost belief(gp, s.risk.cost);
    const double bound = std::max(alpha, belief.risk(step.state.q.head<2>())) + allowance;
    for (std::size_t i = next_state; i < r.executed.size() && r.executed[i].t <= t_end + 1e-9; ++i) {
      const Eigen::Vector2d p = r.executed[i].q.head<2>();
      ASSERT_LE(belief.risk(p), bound) << name << " step " << step.step << " at t = " << r.executed[i].t;
    }
  }
}

// Over every shipped scenario and an episode of a point and of a car campaign: the robot
// never drove where the belief of the moment said r_β > α.
TEST(Supervisor, EveryFollowedPlanWasUnderAlphaByTheBeliefWhenAccepted) {
  for (const char* name : {"experiment2_car", "source_on_line", "corridor", "experiment1_bitstar"}) {
    const Scenario s = loadShipped(name);
    expectExecutedUnderAlphaByTheBeliefOfItsStep(s, runScenario(s), name);
  }
  for (const char* campaign : {"point_small", "car_small"}) {
    const CampaignConfig config =
        loadCampaign(std::string(RISKPLAN_SOURCE_DIR) + "/data/campaigns/" + campaign + ".yaml");
    for (const int episode : {1}) {
      const Scenario s = variantScenario(config, episodeScenario(config, episode), 0);
      expectExecutedUnderAlphaByTheBeliefOfItsStep(
          s, runScenario(s), std::string(campaign) + " episode " + std::to_string(episode));
    }
  }
}

// Flexible arrival: a car whose route must detour far beyond what the duration allows still
// reaches the goal (the horizon grows at the nominal speed).
TEST(Supervisor, CarReachesItsGoalAfterALongDetour) {
  Scenario s = loadShipped("experiment2_car");
  s.duration_s = 9.0;  // the straight line's time at 0.9 m/s; the detour is longer
  s.mission_time_limit_s = 60.0;  // room for the detour at the nominal speed
  // The horizon's growth, at the nominal speed: with stop_evidence (0.5) this car crawls the
  // unread detour and the stall rule ends it 1.6 m short after 60 s (docs/results.md).
  s.risk.stop_evidence = 0.0;
  s.map.obstacles.circles.front().radius = 2.6;
  const EpisodeResult r = runScenario(s);
  EXPECT_TRUE(r.metrics.goal_reached) << r.metrics.verdict << " " << r.metrics.final_goal_distance_m;
  EXPECT_TRUE(r.metrics.collision_free);
  EXPECT_GT(r.metrics.time_to_goal_s, s.duration_s);
}

// The hybrid planner under the same supervisor: on the junction map whose short route crosses
// a source and on the shipped source_on_line, judged on the truth (dense collision check, max g
// along the executed path) and by the belief of each step; its searches are on record.
TEST(Supervisor, HybridPlannerStaysUnderAlphaAndRecordsItsSearches) {
  Scenario junction = loadScenario(std::string(RISKPLAN_SOURCE_DIR) +
                                   "/tests/data/hybrid/junction_loop.yaml");
  Scenario line = loadShipped("source_on_line");
  line.planner.type = PlannerKind::kHybrid;
  for (const Scenario* s : {&junction, &line}) {
    const EpisodeResult r = runScenario(*s);
    EXPECT_TRUE(r.metrics.collision_free) << s->name;
    EXPECT_LE(r.metrics.max_true_hazard, s->risk.cost.alpha) << s->name;
    expectExecutedUnderAlphaByTheBeliefOfItsStep(*s, r, s->name);
    ASSERT_TRUE(r.steps.front().update.global_search.has_value()) << s->name;
    EXPECT_EQ(r.steps.front().update.global_search->trigger, "start");
    int searches = 0;
    for (const StepRecord& step : r.steps) {
      if (!step.update.global_search) continue;
      ++searches;
      const GlobalSearchRecord& g = *step.update.global_search;
      EXPECT_TRUE(g.trigger == "start" || g.trigger == "rejected" || g.trigger == "crossing")
          << g.trigger;
      EXPECT_LE(g.passed, g.candidates);
      EXPECT_LE(g.winner, g.candidates);
    }
    EXPECT_EQ(searches, r.metrics.global_searches);
  }
}

// Same scenario and seed, same run: every executed state and every metric.
TEST(Supervisor, HybridRunsAreDeterministic) {
  const Scenario s = loadScenario(std::string(RISKPLAN_SOURCE_DIR) +
                                  "/tests/data/hybrid/junction_loop.yaml");
  const EpisodeResult a = runScenario(s);
  const EpisodeResult b = runScenario(s);
  ASSERT_EQ(a.executed.size(), b.executed.size());
  for (std::size_t i = 0; i < a.executed.size(); ++i) {
    ASSERT_EQ(a.executed[i].q, b.executed[i].q) << i;
  }
  EXPECT_EQ(a.metrics.max_true_hazard, b.metrics.max_true_hazard);
  EXPECT_EQ(a.metrics.path_length_m, b.metrics.path_length_m);
  EXPECT_EQ(a.metrics.verdict, b.metrics.verdict);
  EXPECT_EQ(a.metrics.global_searches, b.metrics.global_searches);
}

// The default planning knee sits max(0.1 g, min(3δ, g − δ)) below α, g = α − prior risk and δ
// the execution margin: three margins down where the gap allows, at least one margin above the
// prior, and a tenth of the gap where the prior sits within δ of α (the shipped scenarios).
TEST(PlanningThreshold, DefaultKneeKeepsThreeExecutionMarginsWhereTheGapAllows) {
  Scenario s = campaignEpisode("point_small", 0, 36.0);  // CVaR 0.05, s_f = 14: prior 28.9
  const double alpha = s.risk.cost.alpha;
  ASSERT_LT(alpha - priorRisk(s), executionMargin(s));
  EXPECT_NEAR(alphaPlan(s), alpha - 0.1 * (alpha - priorRisk(s)), 1e-12);
  s.risk.cost.metric = RiskMetricKind::kValueAtRisk;
  s.risk.cost.beta = 0.1;  // prior 1.28 s_f = 17.9, δ = 1.28 σ_n = 0.91
  const double delta = executionMargin(s);
  EXPECT_NEAR(alphaPlan(s), alpha - 3.0 * delta, 1e-12);
  EXPECT_LT(alphaPlan(s), alpha - delta);
  s.risk.cost.metric = RiskMetricKind::kConditionalValueAtRisk;
  s.risk.cost.beta = 0.05;
  s.gp.hyperparameters.signal_variance = 144.0;  // prior 24.8, δ = 1.46: 3δ > g − δ = 3.8
  EXPECT_NEAR(alphaPlan(s), priorRisk(s) + executionMargin(s), 1e-12);
  s.risk.cost.metric = RiskMetricKind::kExpectation;  // δ = 0: a tenth of the gap, 0.1 α
  EXPECT_NEAR(alphaPlan(s), 0.9 * alpha, 1e-12);
  s.risk.alpha_plan = 12.0;  // the key wins
  EXPECT_EQ(alphaPlan(s), 12.0);
}

// point_small episode 4 run with VaR (β 0.05): its prior risk 23.0 sits 7 under α = 30. With the
// knee a tenth of that gap down (29.3, the default before; within δ = 1.16 of α, above the
// execution bound α − δ the plan check holds the next move to) the robot plans along the
// belief's contour, its moves are refused and repaired one after the other, and it meets a
// source's flank at speed: g = 39.5 on the truth. Three margins down (26.5) it reaches the goal
// under α.
TEST(PlanningThreshold, AVaRRobotWhosePriorIsFarUnderAlphaStaysUnderItWithTheDefaultKnee) {
  Scenario s = campaignEpisode("point_small", 4, 36.0);
  s.risk.cost.metric = RiskMetricKind::kValueAtRisk;
  checkScenarioValues(s);
  const EpisodeResult with_default = runScenario(s);
  EXPECT_TRUE(with_default.metrics.goal_reached) << with_default.metrics.verdict_reason;
  EXPECT_TRUE(with_default.metrics.collision_free);
  EXPECT_LE(with_default.metrics.max_true_hazard, s.risk.cost.alpha);

  Scenario near_alpha = s;
  near_alpha.risk.alpha_plan = s.risk.cost.alpha - 0.1 * (s.risk.cost.alpha - priorRisk(s));
  const EpisodeResult with_near = runScenario(near_alpha);
  EXPECT_GT(with_near.metrics.max_true_hazard, s.risk.cost.alpha);  // the case
}

}  // namespace
}  // namespace riskplan
