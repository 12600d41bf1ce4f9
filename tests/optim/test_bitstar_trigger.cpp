// ReplanTrigger (docs/math.md#event-trigger) on GPs filled by hand: fires when a sample
// reveals hazard on the plan beyond the conservative snapshot bound, stays silent when samples
// confirm the belief.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/optim/bitstar_trigger.h"

namespace riskplan {
namespace {

constexpr double kSignalVariance = 400.0;  // s_f², σ_prior = 20
constexpr double kLengthScale = 1.0;
constexpr double kNoiseVariance = 0.5;
constexpr double kPlanSpacing = 0.1;  // m

std::shared_ptr<GaussianProcess> makeGp() {
  return std::make_shared<GaussianProcess>(
      GpHyperparameters{kSignalVariance, kLengthScale, kNoiseVariance});
}

// Straight plan from (0, 0) to (length, 0).
std::vector<Eigen::Vector2d> straightPlan(double length) {
  std::vector<Eigen::Vector2d> points;
  const int n = static_cast<int>(std::round(length / kPlanSpacing));
  for (int i = 0; i <= n; ++i) points.emplace_back(i * kPlanSpacing, 0.0);
  return points;
}

double cvar(const GaussianProcess& gp, double beta, const Eigen::Vector2d& x) {
  const GpPrediction g = gp.predict(x, false);
  return RiskMetric(RiskMetricKind::kConditionalValueAtRisk, beta).value(g.mean, g.stddev);
}

TEST(ReplanTrigger, RejectsInvalidParameters) {
  auto gp = makeGp();
  EXPECT_THROW(ReplanTrigger(nullptr, {}), std::invalid_argument);
  EXPECT_THROW(ReplanTrigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.05}),
               std::invalid_argument);
  EXPECT_THROW(ReplanTrigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.1}),
               std::invalid_argument);
  EXPECT_THROW(ReplanTrigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.0}),
               std::invalid_argument);
  EXPECT_NO_THROW(ReplanTrigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01}));
}

TEST(ReplanTrigger, SnapshotStoresConservativeRiskOfThePlanningGp) {
  auto gp = makeGp();
  gp->addSample({0.0, 0.0}, 3.0);
  ReplanTrigger trigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01});
  const std::vector<Eigen::Vector2d> plan = straightPlan(3.0);
  trigger.snapshot(plan);
  ASSERT_EQ(trigger.bounds().size(), plan.size());
  EXPECT_EQ(trigger.snapshotRevision(), gp->revision());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    EXPECT_DOUBLE_EQ(trigger.bounds()[i], cvar(*gp, 0.01, plan[i]));
    EXPECT_GT(trigger.bounds()[i], cvar(*gp, 0.05, plan[i]));  // β′ < β is more conservative
  }
  // Unchanged GP: cannot fire.
  EXPECT_FALSE(trigger.check().has_value());
}

TEST(ReplanTrigger, FiresWhenASampleRevealsHazardOnThePlan) {
  auto gp = makeGp();
  // The robot has seen low hazard along the first metre.
  for (int i = 0; i <= 4; ++i) gp->addSample({0.25 * i, 0.0}, 2.0);
  ReplanTrigger trigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01});
  trigger.snapshot(straightPlan(8.0));

  // Samples at 3–3.5 m ahead reveal a hazard of 80.
  gp->addSample({3.0, 0.2}, 80.0);
  gp->addSample({3.5, -0.2}, 80.0);
  const auto event = trigger.check();
  ASSERT_TRUE(event.has_value());
  EXPECT_GT(event->risk, event->bound);
  EXPECT_DOUBLE_EQ(event->bound, trigger.bounds()[event->index]);
  EXPECT_EQ(event->point, trigger.points()[event->index]);
  // The firing point is on the rising flank before the hazard, not in the seen first metre.
  EXPECT_GT(event->point.x(), 1.0);
  EXPECT_LE(event->point.x(), 3.5);
  // It is the first such point.
  for (std::size_t i = 0; i < event->index; ++i) {
    EXPECT_LE(cvar(*gp, 0.05, trigger.points()[i]), trigger.bounds()[i]) << i;
  }
  // The plan's end (x = 8) is far from every sample: still the prior there, silent.
  const std::size_t past = trigger.points().size() - 1;
  EXPECT_FALSE(trigger.check(past).has_value());
}

TEST(ReplanTrigger, FiresOnlyAboveTheConservativeBound) {
  // One unexplored plan point: prior σ = 20, so r_0.05 = 2.063·20 = 41.3 and r_0.01 = 53.3.
  auto gp = makeGp();
  gp->addSample({-50.0, 0.0}, 0.0);  // far away: the plan is in the prior
  ReplanTrigger trigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01});
  const Eigen::Vector2d x_bar(2.0, 0.0);
  trigger.snapshot({x_bar});
  const double planned_risk = cvar(*gp, 0.05, x_bar);
  const double bound = trigger.bounds()[0];
  ASSERT_NEAR(bound, 2.6652 * std::sqrt(kSignalVariance), 0.01);

  // A reading of 45 at x̄ raises the risk above what the plan assumed, but not above the bound.
  auto gp_moderate = std::make_shared<GaussianProcess>(*gp);
  ReplanTrigger moderate(gp_moderate, trigger.parameters());
  moderate.snapshot({x_bar});
  gp_moderate->addSample(x_bar, 45.0);
  EXPECT_GT(cvar(*gp_moderate, 0.05, x_bar), planned_risk);
  EXPECT_LT(cvar(*gp_moderate, 0.05, x_bar), bound);
  EXPECT_FALSE(moderate.check().has_value());

  // A reading of 60 exceeds it.
  gp->addSample(x_bar, 60.0);
  const auto event = trigger.check();
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ(event->index, 0u);
  EXPECT_GT(event->risk, bound);
}

TEST(ReplanTrigger, SilentWhenSamplesConfirmTheBelief) {
  auto gp = makeGp();
  // The plan runs through a region known to be at hazard ≈ 10 ± noise.
  for (int i = 0; i <= 24; ++i) gp->addSample({0.25 * i, 0.0}, 10.0 + ((i % 2) ? 0.3 : -0.3));
  const std::vector<Eigen::Vector2d> plan = straightPlan(6.0);
  ReplanTrigger trigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01});
  trigger.snapshot(plan);

  // New readings equal to the current posterior mean, on and near the plan.
  for (int i = 0; i <= 12; ++i) {
    const Eigen::Vector2d p(0.5 * i + 0.1, 0.05);
    gp->addSample(p, gp->predict(p, false).mean);
  }
  EXPECT_FALSE(trigger.check().has_value());
  // Samples far from the plan do not matter either.
  gp->addSample({20.0, 20.0}, 90.0);
  EXPECT_FALSE(trigger.check().has_value());
}

TEST(ReplanTrigger, SkipsTheTraversedPartOfThePlan) {
  auto gp = makeGp();
  for (int i = 0; i <= 8; ++i) gp->addSample({0.25 * i, 0.0}, 1.0);
  ReplanTrigger trigger(gp, {RiskMetricKind::kConditionalValueAtRisk, 0.05, 0.01});
  trigger.snapshot(straightPlan(6.0));
  gp->addSample({0.5, 0.0}, 70.0);  // hazard behind the robot (at x = 0.5)
  gp->addSample({0.6, 0.0}, 70.0);
  const auto from_start = trigger.check(0);
  ASSERT_TRUE(from_start.has_value());
  EXPECT_LT(from_start->point.x(), 1.5);
  // The robot is at x = 4: the part behind it is not checked.
  const auto ahead = trigger.check(40);
  EXPECT_FALSE(ahead.has_value());
}

TEST(ReplanTrigger, ExpectationComparesMeans) {
  auto gp = makeGp();
  gp->addSample({0.0, 0.0}, 5.0);
  ReplanTrigger trigger(gp, {RiskMetricKind::kExpectation, 0.5, 0.1});
  trigger.snapshot({{0.0, 0.0}});
  gp->addSample({0.0, 0.0}, 5.0 - 1.0);  // the mean falls: silent
  EXPECT_FALSE(trigger.check().has_value());
  gp->addSample({0.0, 0.0}, 5.0 + 8.0);  // the mean rises above the planned one: fires
  EXPECT_TRUE(trigger.check().has_value());
}

}  // namespace
}  // namespace riskplan
