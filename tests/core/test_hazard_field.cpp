#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "riskplan/core/hazard_field.h"

namespace riskplan {
namespace {

constexpr double kValueTolerance = 1e-12;
constexpr double kStep = 1e-6;               // central-difference step, m
constexpr double kGradientTolerance = 1e-6;  // relative to the field's gain

HazardSource makeSource(double gain, Eigen::Vector2d centre, double phase) {
  HazardSource source;
  source.gain = gain;
  source.centre = centre;
  source.phase = phase;
  return source;
}

Eigen::Vector2d centralDifference(const HazardField& field, const Eigen::Vector2d& p) {
  Eigen::Vector2d gradient;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step(j) = kStep;
    gradient(j) = (field.value(p + step) - field.value(p - step)) / (2.0 * kStep);
  }
  return gradient;
}

TEST(HazardSource, PeakOrbitsTheCentre) {
  const HazardSource source = makeSource(100.0, {2.0, -1.0}, 0.25);
  // τ = ¼: sin 2πτ = 1, cos 2πτ = 0, so the peak is r = 1.5 m along +x from the centre.
  EXPECT_NEAR(source.peak().x(), 3.5, kValueTolerance);
  EXPECT_NEAR(source.peak().y(), -1.0, kValueTolerance);
  const HazardSource at_zero = makeSource(100.0, {0.0, 0.0}, 0.0);
  EXPECT_NEAR(at_zero.peak().x(), 0.0, kValueTolerance);
  EXPECT_NEAR(at_zero.peak().y(), 1.5, kValueTolerance);
}

TEST(HazardField, SingleSourcePeaksAtGainWithZeroGradient) {
  const HazardSource source = makeSource(87.0, {1.0, 2.0}, 0.3);
  const HazardField field({source});
  Eigen::Vector2d gradient;
  EXPECT_NEAR(field.value(source.peak(), &gradient), 87.0, kValueTolerance * 87.0);
  EXPECT_NEAR(gradient.norm(), 0.0, kValueTolerance);
  // The peak is a strict maximum.
  EXPECT_LT(field.value(source.peak() + Eigen::Vector2d(0.01, 0.0)), 87.0);
  EXPECT_LT(field.value(source.peak() + Eigen::Vector2d(0.0, -0.01)), 87.0);
}

TEST(HazardField, SquaredExponentAlongEachAxis) {
  const HazardSource source = makeSource(100.0, {0.0, 0.0}, 0.6);
  const HazardField field({source});
  const double e_inverse = std::exp(-1.0);
  // One width away along x gives k·e⁻¹; along y uses w₂. An unsquared exponent would differ.
  EXPECT_NEAR(field.value(source.peak() + Eigen::Vector2d(source.width_x, 0.0)), 100.0 * e_inverse,
              1e-10);
  EXPECT_NEAR(field.value(source.peak() + Eigen::Vector2d(0.0, -source.width_y)), 100.0 * e_inverse,
              1e-10);
  EXPECT_NEAR(field.value(source.peak() + Eigen::Vector2d(2.0 * source.width_x, 0.0)),
              100.0 * std::exp(-4.0), 1e-10);
}

TEST(HazardField, GradientMatchesCentralDifferences) {
  const HazardField field({makeSource(100.0, {0.0, 0.0}, 0.1), makeSource(60.0, {3.0, 1.0}, 0.7)});
  const std::vector<Eigen::Vector2d> points = {{0.3, 1.2},  {-0.8, 0.4}, {2.0, 1.5},
                                               {3.5, -0.2}, {1.4, 0.9},  {6.0, 5.0}};
  for (const Eigen::Vector2d& p : points) {
    Eigen::Vector2d analytic;
    field.value(p, &analytic);
    const Eigen::Vector2d numeric = centralDifference(field, p);
    EXPECT_NEAR(analytic.x(), numeric.x(), kGradientTolerance * 100.0) << p.transpose();
    EXPECT_NEAR(analytic.y(), numeric.y(), kGradientTolerance * 100.0) << p.transpose();
  }
}

TEST(HazardField, SourcesAdd) {
  const HazardSource a = makeSource(100.0, {0.0, 0.0}, 0.1);
  const HazardSource b = makeSource(40.0, {1.0, 0.5}, 0.8);
  const HazardField both({a, b});
  const HazardField only_a({a});
  const HazardField only_b({b});
  for (const Eigen::Vector2d& p :
       std::vector<Eigen::Vector2d>{{0.0, 0.0}, {0.5, 1.5}, {1.2, -0.3}, a.peak(), b.peak()}) {
    Eigen::Vector2d g_both, g_a, g_b;
    const double sum = only_a.value(p, &g_a) + only_b.value(p, &g_b);
    EXPECT_NEAR(both.value(p, &g_both), sum, kValueTolerance * 140.0);
    EXPECT_NEAR((g_both - g_a - g_b).norm(), 0.0, kValueTolerance * 140.0);
  }
  // Overlapping sources make the combined peak exceed either gain.
  EXPECT_GT(both.value(a.peak()), 100.0);
}

TEST(HazardField, EmptyFieldIsZero) {
  const HazardField field;
  Eigen::Vector2d gradient(1.0, 1.0);
  EXPECT_EQ(field.value({1.0, 2.0}, &gradient), 0.0);
  EXPECT_EQ(gradient, Eigen::Vector2d::Zero());
}

TEST(HazardField, RejectsInvalidSources) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  HazardSource source;
  source.width_x = 0.0;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source = HazardSource{};
  source.width_y = -1.0;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source = HazardSource{};
  source.width_x = nan;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source = HazardSource{};
  source.phase = -0.01;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source.phase = 1.01;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source.phase = nan;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source = HazardSource{};
  source.centre.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  source = HazardSource{};
  source.gain = nan;
  EXPECT_THROW(HazardField({source}), std::invalid_argument);
  // The boundaries of the phase interval are allowed.
  source = HazardSource{};
  source.phase = 1.0;
  EXPECT_NO_THROW(HazardField({source}));
  EXPECT_NEAR((source.peak() - makeSource(100.0, {0.0, 0.0}, 0.0).peak()).norm(), 0.0, 1e-12);
}

TEST(HazardSensor, NoiseHasTheConfiguredVariance) {
  constexpr double kNoiseVariance = 0.5;
  constexpr int kReadings = 200000;
  // Standard errors: mean σ/√N ≈ 1.6e-3, variance σ²√(2/N) ≈ 1.6e-3; tolerances are ≥ 6×.
  constexpr double kMeanTolerance = 0.01;
  constexpr double kVarianceTolerance = 0.01;
  const HazardField field({makeSource(100.0, {0.0, 0.0}, 0.0)});
  HazardSensor sensor(field, kNoiseVariance, 42);
  const Eigen::Vector2d p(0.4, 1.1);
  const double truth = field.value(p);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < kReadings; ++i) {
    const double error = sensor.measure(p) - truth;
    sum += error;
    sum_sq += error * error;
  }
  const double mean = sum / kReadings;
  const double variance = (sum_sq - kReadings * mean * mean) / (kReadings - 1);
  EXPECT_NEAR(mean, 0.0, kMeanTolerance);
  EXPECT_NEAR(variance, kNoiseVariance, kVarianceTolerance);
  EXPECT_EQ(sensor.noiseVariance(), kNoiseVariance);
}

TEST(HazardSensor, SameSeedSameReadings) {
  const HazardField field({makeSource(100.0, {0.0, 0.0}, 0.0)});
  HazardSensor first(field, 0.5, 7);
  HazardSensor second(field, 0.5, 7);
  HazardSensor other(field, 0.5, 8);
  bool any_different = false;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d p(0.05 * i, 1.0);
    const double a = first.measure(p);
    EXPECT_EQ(a, second.measure(p));
    any_different = any_different || (a != other.measure(p));
  }
  EXPECT_TRUE(any_different);
}

TEST(HazardSensor, ZeroNoiseReturnsTheField) {
  const HazardField field({makeSource(100.0, {0.0, 0.0}, 0.0)});
  HazardSensor sensor(field, 0.0, 1);
  const Eigen::Vector2d p(0.3, 0.7);
  EXPECT_EQ(sensor.measure(p), field.value(p));
}

TEST(HazardSensor, RejectsInvalidInput) {
  const HazardField field({makeSource(100.0, {0.0, 0.0}, 0.0)});
  EXPECT_THROW(HazardSensor(field, -0.1, 1), std::invalid_argument);
  EXPECT_THROW(HazardSensor(field, std::numeric_limits<double>::quiet_NaN(), 1),
               std::invalid_argument);
  EXPECT_THROW(HazardSensor(field, std::numeric_limits<double>::infinity(), 1),
               std::invalid_argument);
  HazardSensor sensor(field, 0.5, 1);
  EXPECT_THROW(sensor.measure({std::numeric_limits<double>::quiet_NaN(), 0.0}),
               std::invalid_argument);
  EXPECT_THROW(sensor.measure({0.0, std::numeric_limits<double>::infinity()}),
               std::invalid_argument);
}

// A prior sample is a draw from the GP prior: over many seeds its variance at a point is s_f²
// and its correlation at distance d is exp(−d²/2ℓ²) (the kernel the GP model assumes).
TEST(PriorSampleHazard, CovarianceOverSeedsIsTheKernel) {
  const double s2 = 400.0;
  const double ell = 1.0;
  const Eigen::Vector2d a(2.0, 3.0);
  const Eigen::Vector2d b = a + Eigen::Vector2d(0.6, 0.8);  // d = ℓ
  const int draws = 2000;
  double sum_aa = 0.0, sum_ab = 0.0, sum_a = 0.0;
  for (int seed = 0; seed < draws; ++seed) {
    const HazardField field({}, PriorSampleHazard{s2, ell, 500, static_cast<std::uint64_t>(seed)});
    const double ga = field.value(a);
    const double gb = field.value(b);
    sum_a += ga;
    sum_aa += ga * ga;
    sum_ab += ga * gb;
  }
  // Standard errors over 2000 draws: mean 20/√2000 ≈ 0.45, variance ≈ 400·√(2/2000) ≈ 13.
  EXPECT_NEAR(sum_a / draws, 0.0, 2.0);
  EXPECT_NEAR(sum_aa / draws, s2, 50.0);
  EXPECT_NEAR(sum_ab / draws, s2 * std::exp(-0.5), 50.0);
}

TEST(PriorSampleHazard, GradientMatchesCentralDifferencesAndSeedFixesTheField) {
  const PriorSampleHazard prior{196.0, 0.8, 300, 7};
  const HazardField field({}, prior);
  const HazardField again({}, prior);
  const double h = 1e-6;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d(4.0, -2.5)}) {
    Eigen::Vector2d gradient;
    const double g = field.value(p, &gradient);
    EXPECT_EQ(g, again.value(p));
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d e = Eigen::Vector2d::Unit(i) * h;
      EXPECT_NEAR(gradient[i], (field.value(p + e) - field.value(p - e)) / (2.0 * h), 1e-5);
    }
  }
  EXPECT_NE(field.value(Eigen::Vector2d(1, 1)),
            HazardField({}, PriorSampleHazard{196.0, 0.8, 300, 8}).value(Eigen::Vector2d(1, 1)));
  EXPECT_THROW(HazardField({}, PriorSampleHazard{196.0, 0.0, 300, 7}), std::invalid_argument);
  EXPECT_THROW(HazardField({}, PriorSampleHazard{196.0, 1.0, 0, 7}), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
