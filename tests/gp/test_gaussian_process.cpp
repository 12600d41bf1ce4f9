#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "riskplan/gp/gaussian_process.h"

namespace riskplan {
namespace {

constexpr double kStep = 1e-5;               // central-difference step, m
constexpr double kGradientTolerance = 1e-7;  // relative to the quantity's scale
constexpr double kDenseTolerance = 1e-9;     // against explicit-inverse formulas
constexpr double kAppendTolerance = 1e-9;    // append vs full refactor, relative

struct Dataset {
  std::vector<Eigen::Vector2d> x;
  std::vector<double> z;
};

// A smooth hazard-like surface plus noise on [0, 6]², fixed seed.
Dataset makeDataset(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 6.0);
  std::normal_distribution<double> noise(0.0, 0.7);
  Dataset data;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p(uniform(rng), uniform(rng));
    const double g = 60.0 * std::exp(-(p - Eigen::Vector2d(2.0, 3.0)).squaredNorm() / 2.0) +
                     25.0 * std::sin(p.x()) * std::cos(0.5 * p.y());
    data.x.push_back(p);
    data.z.push_back(g + noise(rng));
  }
  return data;
}

GaussianProcess makeGp(const Dataset& data, GpHyperparameters h = {}) {
  GaussianProcess gp(h);
  for (std::size_t i = 0; i < data.x.size(); ++i) gp.addSample(data.x[i], data.z[i]);
  return gp;
}

// Dense reference quantities with an explicit inverse (fine for small n in a test).
struct DenseReference {
  Eigen::MatrixXd k_inv;
  Eigen::VectorXd z;
  GpHyperparameters h;
  std::vector<Eigen::Vector2d> x;

  DenseReference(const Dataset& data, const GpHyperparameters& hyper) : h(hyper), x(data.x) {
    const int n = static_cast<int>(data.x.size());
    Eigen::MatrixXd k(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) k(i, j) = kernel(data.x[i], data.x[j]);
    }
    k.diagonal().array() += h.noise_variance;
    k_inv = k.inverse();
    z = Eigen::Map<const Eigen::VectorXd>(data.z.data(), n);
    log_det = 2.0 * Eigen::MatrixXd(k.llt().matrixL()).diagonal().array().log().sum();
  }
  double kernel(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    return h.signal_variance *
           std::exp(-(a - b).squaredNorm() / (2.0 * h.length_scale * h.length_scale));
  }
  Eigen::VectorXd kVector(const Eigen::Vector2d& p) const {
    Eigen::VectorXd k(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) k(i) = kernel(x[i], p);
    return k;
  }
  Eigen::MatrixXd jacobian(const Eigen::Vector2d& p) const {  // n×2, rows ∂κ(x_i, p)/∂p
    Eigen::MatrixXd j(x.size(), 2);
    for (std::size_t i = 0; i < x.size(); ++i) {
      j.row(i) = -(p - x[i]).transpose() * kernel(x[i], p) / (h.length_scale * h.length_scale);
    }
    return j;
  }
  double mean(const Eigen::Vector2d& p) const { return kVector(p).dot(k_inv * z); }
  double variance(const Eigen::Vector2d& p) const {
    const Eigen::VectorXd k = kVector(p);
    return h.signal_variance - k.dot(k_inv * k);
  }
  Eigen::Matrix2d gradientCovariance(const Eigen::Vector2d& p) const {
    const Eigen::MatrixXd j = jacobian(p);
    return h.signal_variance / (h.length_scale * h.length_scale) * Eigen::Matrix2d::Identity() -
           j.transpose() * k_inv * j;
  }
  double logLikelihood() const {
    return -0.5 * z.dot(k_inv * z) - 0.5 * log_det -
           0.5 * static_cast<double>(z.size()) * std::log(2.0 * M_PI);
  }
  double log_det = 0.0;
};

std::vector<Eigen::Vector2d> queryPoints(const Dataset& data) {
  return {data.x[0] + Eigen::Vector2d(0.03, -0.02),  // next to a sample
          data.x[3],                                 // on a sample
          {3.0, 3.0},                                // inside the data
          {0.2, 5.7},                                // at the edge
          {9.0, 9.0},                                // ~3ℓ outside the data
          {-20.0, 4.0}};                             // far: the prior
}

TEST(GaussianProcess, ZeroSamplesGivePrior) {
  const GpHyperparameters h{250.0, 1.3, 0.4};
  const GaussianProcess gp(h);
  EXPECT_EQ(gp.numSamples(), 0u);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-3.0, 7.0)}) {
    const GpPrediction prediction = gp.predict(p);
    EXPECT_EQ(prediction.mean, 0.0);
    EXPECT_EQ(prediction.variance, 250.0);
    EXPECT_DOUBLE_EQ(prediction.stddev, std::sqrt(250.0));
    EXPECT_EQ(prediction.d_mean, Eigen::Vector2d::Zero());
    EXPECT_EQ(prediction.d_variance, Eigen::Vector2d::Zero());
    EXPECT_EQ(prediction.d_stddev, Eigen::Vector2d::Zero());
    const Eigen::Matrix2d covariance = gp.gradientCovariance(p);
    EXPECT_NEAR((covariance - 250.0 / (1.3 * 1.3) * Eigen::Matrix2d::Identity()).norm(), 0.0,
                1e-12);
  }
  Eigen::Vector3d gradient(1.0, 1.0, 1.0);
  EXPECT_EQ(gp.logMarginalLikelihood(&gradient), 0.0);
  EXPECT_EQ(gradient, Eigen::Vector3d::Zero());
}

TEST(GaussianProcess, RejectsNonFiniteSamplesAndBadHyperparameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  GaussianProcess gp;
  gp.addSample({1.0, 1.0}, 3.0);
  const std::uint64_t revision = gp.revision();
  EXPECT_THROW(gp.addSample({nan, 0.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(gp.addSample({0.0, inf}, 1.0), std::invalid_argument);
  EXPECT_THROW(gp.addSample({0.0, 0.0}, nan), std::invalid_argument);
  EXPECT_THROW(gp.addSample({0.0, 0.0}, -inf), std::invalid_argument);
  EXPECT_EQ(gp.numSamples(), 1u);
  EXPECT_EQ(gp.revision(), revision);
  EXPECT_TRUE(std::isfinite(gp.predict({1.0, 1.0}).mean));

  EXPECT_THROW(GaussianProcess(GpHyperparameters{0.0, 1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(GaussianProcess(GpHyperparameters{1.0, -1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(GaussianProcess(GpHyperparameters{1.0, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(GaussianProcess(GpHyperparameters{nan, 1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(GaussianProcess(GpHyperparameters{1.0, inf, 0.5}), std::invalid_argument);
  EXPECT_THROW(gp.setHyperparameters(GpHyperparameters{1.0, 1.0, -0.5}), std::invalid_argument);
}

TEST(GaussianProcess, PosteriorMatchesDenseFormulas) {
  const Dataset data = makeDataset(40, 1);
  const GpHyperparameters h{400.0, 1.1, 0.5};
  const GaussianProcess gp = makeGp(data, h);
  const DenseReference dense(data, h);
  for (const Eigen::Vector2d& p : queryPoints(data)) {
    const GpPrediction prediction = gp.predict(p);
    EXPECT_NEAR(prediction.mean, dense.mean(p), kDenseTolerance * 100.0) << p.transpose();
    EXPECT_NEAR(prediction.variance, dense.variance(p), kDenseTolerance * 400.0) << p.transpose();
    EXPECT_NEAR(prediction.stddev, std::sqrt(dense.variance(p)), 1e-6) << p.transpose();

    const Eigen::Matrix2d expected = dense.gradientCovariance(p);
    const Eigen::Matrix2d covariance = gp.gradientCovariance(p);
    EXPECT_NEAR((covariance - expected).norm(), 0.0, kDenseTolerance * expected.norm())
        << p.transpose();
    Eigen::Matrix2d shared;
    const GpPrediction combined = gp.predictWithGradientCovariance(p, &shared);
    EXPECT_NEAR((shared - expected).norm(), 0.0, kDenseTolerance * expected.norm());
    // Same quantities by another solve order (∇σ² from L⁻¹J instead of K⁻¹k).
    EXPECT_EQ(combined.mean, prediction.mean);
    EXPECT_EQ(combined.variance, prediction.variance);
    EXPECT_NEAR((combined.d_variance - prediction.d_variance).norm(), 0.0,
                kDenseTolerance * std::max(1.0, prediction.d_variance.norm()));
    EXPECT_NEAR((combined.d_stddev - prediction.d_stddev).norm(), 0.0,
                kDenseTolerance * std::max(1.0, prediction.d_stddev.norm()));
    // Cov[∂g/∂x] is a covariance: symmetric, positive semidefinite.
    EXPECT_NEAR(covariance(0, 1), covariance(1, 0), 1e-9);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues().minCoeff(),
              -1e-9);
  }
  // Without gradient the values agree and the gradients are left zero.
  const GpPrediction lean = gp.predict({3.0, 3.0}, false);
  EXPECT_NEAR(lean.mean, gp.predict({3.0, 3.0}).mean, 1e-12 * 100.0);
  EXPECT_NEAR(lean.variance, gp.predict({3.0, 3.0}).variance, 1e-12 * 400.0);
  EXPECT_EQ(lean.d_mean, Eigen::Vector2d::Zero());
  EXPECT_EQ(lean.d_stddev, Eigen::Vector2d::Zero());
}

// meanNoiseStddev(x) is the spread of μ(x) over the readings' noise alone: readings of a zero
// field along a line (the supervisor's case, a point ahead of the robot's last reading), drawn
// 4000 times; the sample standard deviation of μ(x) matches it at points inside, at the end of
// and beyond the readings, and it is 0 without data.
TEST(GaussianProcess, MeanNoiseStddevIsTheSpreadOfTheMeanOverNoiseAlone) {
  const GpHyperparameters h{45.0, 1.0, 0.5};
  EXPECT_EQ(GaussianProcess(h).meanNoiseStddev(Eigen::Vector2d(1.0, 1.0)), 0.0);
  std::vector<Eigen::Vector2d> readings;
  for (int i = 0; i < 8; ++i) readings.emplace_back(1.0 + 0.1 * i, 5.0);
  const std::vector<Eigen::Vector2d> points{{1.3, 5.0}, {1.7, 5.0}, {2.5, 5.0}, {3.2, 5.2}};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, std::sqrt(h.noise_variance));
  std::vector<double> sum(points.size(), 0.0), sum2(points.size(), 0.0);
  const int draws = 4000;
  GaussianProcess reference(h);
  for (const Eigen::Vector2d& x : readings) reference.addSample(x, 0.0);
  for (int d = 0; d < draws; ++d) {
    GaussianProcess gp(h);
    for (const Eigen::Vector2d& x : readings) gp.addSample(x, noise(rng));
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double mu = gp.predictMean(points[k]);
      sum[k] += mu;
      sum2[k] += mu * mu;
    }
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double mean = sum[k] / draws;
    const double sd = std::sqrt(sum2[k] / draws - mean * mean);
    const double predicted = reference.meanNoiseStddev(points[k]);
    EXPECT_GT(predicted, 0.0);
    // 4000 draws: the sample standard deviation is within about 1.1 % (one σ) of the truth.
    EXPECT_NEAR(sd, predicted, 0.05 * predicted) << "at x = " << points[k].x();
  }
}

TEST(GaussianProcess, GradientsMatchCentralDifferences) {
  const Dataset data = makeDataset(60, 2);
  const GaussianProcess gp = makeGp(data, {400.0, 1.0, 0.5});
  for (const Eigen::Vector2d& p : queryPoints(data)) {
    const GpPrediction at = gp.predict(p);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step(j) = kStep;
      const GpPrediction plus = gp.predict(p + step, false);
      const GpPrediction minus = gp.predict(p - step, false);
      const double d_mean = (plus.mean - minus.mean) / (2.0 * kStep);
      const double d_variance = (plus.variance - minus.variance) / (2.0 * kStep);
      const double d_stddev = (plus.stddev - minus.stddev) / (2.0 * kStep);
      // Scales: mean ~ 100, variance ~ s_f² = 400, stddev ~ 20 (per metre).
      EXPECT_NEAR(at.d_mean(j), d_mean, kGradientTolerance * 100.0) << p.transpose() << " " << j;
      EXPECT_NEAR(at.d_variance(j), d_variance, kGradientTolerance * 400.0)
          << p.transpose() << " " << j;
      EXPECT_NEAR(at.d_stddev(j), d_stddev, kGradientTolerance * 20.0) << p.transpose() << " " << j;
    }
  }
  // Far from the data the posterior is flat; next to it, it is not.
  EXPECT_LT(gp.predict({-20.0, 4.0}).d_mean.norm(), 1e-12);
  EXPECT_GT(gp.predict(data.x[0] + Eigen::Vector2d(0.03, -0.02)).d_variance.norm(), 1e-3);
}

TEST(GaussianProcess, ConcurrentConstQueriesMatchSerialOnes) {
  const Dataset data = makeDataset(150, 6);
  const GaussianProcess gp = makeGp(data);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(0.03 * i, 6.0 - 0.025 * i);
  std::vector<GpPrediction> serial;
  for (const Eigen::Vector2d& p : points) serial.push_back(gp.predict(p));
  std::vector<GpPrediction> first(points.size());
  std::vector<GpPrediction> second(points.size());
  std::thread a([&] {
    for (std::size_t i = 0; i < points.size(); ++i) first[i] = gp.predict(points[i]);
  });
  std::thread b([&] {
    for (std::size_t i = points.size(); i-- > 0;) second[i] = gp.predict(points[i]);
  });
  a.join();
  b.join();
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(first[i].mean, serial[i].mean);
    EXPECT_EQ(second[i].mean, serial[i].mean);
    EXPECT_EQ(first[i].d_stddev, serial[i].d_stddev);
    EXPECT_EQ(second[i].d_stddev, serial[i].d_stddev);
  }
}

TEST(GaussianProcess, AppendMatchesFullRefactor) {
  const Dataset data = makeDataset(200, 3);
  const GpHyperparameters h{400.0, 0.9, 0.5};
  GaussianProcess incremental(h);
  std::uint64_t revision = incremental.revision();
  for (std::size_t i = 0; i < data.x.size(); ++i) {
    incremental.addSample(data.x[i], data.z[i]);
    EXPECT_GT(incremental.revision(), revision);
    revision = incremental.revision();
    const std::size_t n = i + 1;
    if (n != 1 && n != 2 && n != 17 && n != 64 && n != 65 && n != 200) continue;
    GaussianProcess refit = incremental;  // same samples, then refactor from scratch
    refit.setHyperparameters(h);
    EXPECT_GT(refit.revision(), incremental.revision());
    for (const Eigen::Vector2d& p : queryPoints(data)) {
      const GpPrediction a = incremental.predict(p);
      const GpPrediction b = refit.predict(p);
      EXPECT_NEAR(a.mean, b.mean, kAppendTolerance * std::max(1.0, std::abs(b.mean)))
          << n << " " << p.transpose();
      EXPECT_NEAR(a.variance, b.variance, kAppendTolerance * std::max(1.0, b.variance))
          << n << " " << p.transpose();
      EXPECT_NEAR((a.d_mean - b.d_mean).norm(), 0.0,
                  kAppendTolerance * std::max(1.0, b.d_mean.norm()));
    }
    const double log_a = incremental.logMarginalLikelihood();
    const double log_b = refit.logMarginalLikelihood();
    EXPECT_NEAR(log_a, log_b, kAppendTolerance * std::abs(log_b)) << n;
  }
  EXPECT_EQ(incremental.addedJitter(), 0.0);
  // And both agree with the dense formulas.
  const DenseReference dense(data, h);
  EXPECT_NEAR(incremental.logMarginalLikelihood(), dense.logLikelihood(),
              kAppendTolerance * std::abs(dense.logLikelihood()));
  EXPECT_NEAR(incremental.predict({3.0, 3.0}).mean, dense.mean({3.0, 3.0}), 1e-7);
}

// Long missions: the factor is stored at its exact size, n(n+1)/2 doubles plus at most one
// partly filled block of rows and the zeros of each block's corner (≤ 32 rows, ≤ 16 doubles a
// row): ≤ (n + 32)(n + 64)/2 doubles, at every n; a copy predicts like the original.
TEST(GaussianProcess, FactorIsStoredAtItsExactSize) {
  const Dataset data = makeDataset(700, 17);
  GaussianProcess gp;
  const auto triangle = [](std::size_t rows) { return 8 * rows * (rows + 1) / 2; };
  constexpr std::size_t kBlock = detail::PackedLowerTriangle::kRowsPerBlock;
  const auto bound = [](std::size_t rows) { return 8 * (rows + kBlock) * (rows + 2 * kBlock) / 2; };
  for (std::size_t i = 0; i < data.x.size(); ++i) {
    gp.addSample(data.x[i], data.z[i]);
    const std::size_t n = i + 1;
    ASSERT_GE(gp.factorBytes(), triangle(n)) << "n = " << n;
    ASSERT_LE(gp.factorBytes(), bound(n)) << "n = " << n;
  }
  // The capacity-doubling layout it replaces held 1024² doubles (8.4 MB) at n = 700.
  EXPECT_LT(gp.factorBytes(), 8u * 1024u * 1024u / 2u);

  const GaussianProcess copy = gp;
  EXPECT_EQ(copy.factorBytes(), gp.factorBytes());
  for (const Eigen::Vector2d& x : queryPoints(data)) {
    const GpPrediction a = gp.predict(x);
    const GpPrediction b = copy.predict(x);
    EXPECT_EQ(a.mean, b.mean);
    EXPECT_EQ(a.variance, b.variance);
    EXPECT_EQ(a.d_variance, b.d_variance);
  }
  gp.setHyperparameters(gp.hyperparameters());  // refactor: the same exact size
  EXPECT_LE(gp.factorBytes(), bound(data.x.size()));
}

// Each innovation is the reading minus the mean predicted there from the samples before it,
// with that prediction's variance (+ σ_n²), and a refit clears them (they belong to the old
// model).
TEST(GaussianProcess, InnovationsAreReadingsMinusThePriorPrediction) {
  const Dataset data = makeDataset(60, 5);
  GaussianProcess gp;
  for (std::size_t i = 0; i < data.x.size(); ++i) {
    const double predicted = gp.predictMean(data.x[i]);
    const double predicted_variance = gp.predict(data.x[i], false).variance;
    gp.addSample(data.x[i], data.z[i]);
    ASSERT_EQ(gp.innovations().size(), i + 1);
    EXPECT_NEAR(gp.innovations().back(), data.z[i] - predicted, 1e-9 * (1.0 + std::abs(data.z[i])));
    EXPECT_NEAR(gp.innovationVariances().back(),
                predicted_variance + gp.hyperparameters().noise_variance, 1e-7);
  }
  gp.setHyperparameters(gp.hyperparameters());
  EXPECT_TRUE(gp.innovations().empty());
  EXPECT_TRUE(gp.innovationVariances().empty());
}

// One multi-right-hand-side solve for many points gives each point's one-point posterior up
// to rounding: mean, variance, every gradient and the gradient covariance, at sizes inside one
// row block, across several, and with no data at all.
TEST(GaussianProcess, PredictManyEqualsOnePointPredictions) {
  for (const std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{100}}) {
    const Dataset data = makeDataset(n == 0 ? 1 : static_cast<int>(n), 11);
    GaussianProcess gp;
    for (std::size_t i = 0; i < n; ++i) gp.addSample(data.x[i], data.z[i]);
    std::vector<Eigen::Vector2d> xs = {data.x[0], Eigen::Vector2d(9.0, -7.0)};
    for (int k = 0; k < 40; ++k) xs.emplace_back(-2.0 + 0.17 * k, 3.0 - 0.11 * k);
    const auto near = [](double a, double b) {
      return std::abs(a - b) <= 1e-9 * (1.0 + std::abs(b));
    };
    for (const bool with_gradient : {false, true}) {
      std::vector<Eigen::Matrix2d> covariances;
      const std::vector<GpPrediction> plain = gp.predictMany(xs, with_gradient);
      const std::vector<GpPrediction> with_covariance =
          gp.predictMany(xs, with_gradient, &covariances);
      ASSERT_EQ(plain.size(), xs.size());
      ASSERT_EQ(covariances.size(), xs.size());
      for (std::size_t k = 0; k < xs.size(); ++k) {
        const GpPrediction one = gp.predict(xs[k], with_gradient);
        for (const GpPrediction* many : {&plain[k], &with_covariance[k]}) {
          EXPECT_TRUE(near(many->mean, one.mean)) << n << " " << k;
          EXPECT_TRUE(near(many->variance, one.variance)) << n << " " << k;
          EXPECT_TRUE(near(many->stddev, one.stddev)) << n << " " << k;
          for (int j = 0; j < 2; ++j) {
            EXPECT_TRUE(near(many->d_mean(j), one.d_mean(j))) << n << " " << k;
            EXPECT_TRUE(near(many->d_variance(j), one.d_variance(j))) << n << " " << k;
            EXPECT_TRUE(near(many->d_stddev(j), one.d_stddev(j))) << n << " " << k;
          }
        }
        const Eigen::Matrix2d covariance = gp.gradientCovariance(xs[k]);
        for (int e = 0; e < 4; ++e) {
          EXPECT_TRUE(near(covariances[k](e), covariance(e))) << n << " " << k;
        }
      }
    }
  }
}

TEST(GaussianProcess, DuplicateSamplesStayFiniteAndMatchTheClosedForm) {
  // m readings at one isolated point: μ = m s_f² z̄/(m s_f² + σ_n²),
  // σ² = s_f² σ_n²/(m s_f² + σ_n²).
  const GpHyperparameters h{400.0, 1.0, 0.5};
  GaussianProcess gp(h);
  const Eigen::Vector2d p(1.0, 2.0);
  const std::vector<double> readings = {10.0, 11.0, 9.5, 10.5, 10.0};
  double sum = 0.0;
  for (std::size_t m = 1; m <= readings.size(); ++m) {
    gp.addSample(p, readings[m - 1]);
    sum += readings[m - 1];
    const GpPrediction prediction = gp.predict(p);
    const double denominator = m * h.signal_variance + h.noise_variance;
    EXPECT_NEAR(prediction.mean, m * h.signal_variance * (sum / m) / denominator, 1e-9) << m;
    EXPECT_NEAR(prediction.variance, h.signal_variance * h.noise_variance / denominator, 1e-9) << m;
    EXPECT_TRUE(prediction.d_stddev.allFinite());
  }
}

TEST(GaussianProcess, NearSingularKernelStaysFinite) {
  // σ_n² ≪ s_f² with repeated and nearly repeated positions: K is singular to working
  // precision, which exercises the pivot floor (append) and the jitter retry (refactor).
  const GpHyperparameters h{400.0, 1.0, 1e-16};
  GaussianProcess gp(h);
  const Eigen::Vector2d p(0.5, 0.5);
  for (int i = 0; i < 20; ++i) {
    gp.addSample(p + Eigen::Vector2d(1e-9 * i, 0.0), 42.0);
    gp.addSample(p, 42.0);
  }
  gp.addSample({2.0, 0.5}, 10.0);
  EXPECT_GT(gp.addedJitter(), 0.0);  // the pivot floor fired
  const auto check = [&](const GaussianProcess& model) {
    for (const Eigen::Vector2d& q : {p, Eigen::Vector2d(p + Eigen::Vector2d(0.1, 0.0)),
                                     Eigen::Vector2d(2.0, 0.5), Eigen::Vector2d(5.0, 5.0)}) {
      const GpPrediction prediction = model.predict(q);
      EXPECT_TRUE(std::isfinite(prediction.mean)) << q.transpose();
      EXPECT_GE(prediction.variance, 0.0);
      EXPECT_GT(prediction.stddev, 0.0);
      EXPECT_LE(prediction.variance, h.signal_variance * (1.0 + 1e-9));
      EXPECT_TRUE(prediction.d_mean.allFinite());
      EXPECT_TRUE(prediction.d_stddev.allFinite());
    }
    // The repeated reading is reproduced and its variance is tiny.
    EXPECT_NEAR(model.predict(p).mean, 42.0, 1e-3);
    EXPECT_LT(model.predict(p).variance, 1e-3);
    EXPECT_NEAR(model.predict({2.0, 0.5}).mean, 10.0, 1e-3);
    EXPECT_TRUE(std::isfinite(model.logMarginalLikelihood()));
  };
  check(gp);
  GaussianProcess refit = gp;
  refit.setHyperparameters(h);
  check(refit);
  EXPECT_GT(refit.addedJitter(), 0.0);
}

TEST(GaussianProcess, LogLikelihoodGradientMatchesCentralDifferences) {
  constexpr double kLogStep = 1e-5;
  const Dataset data = makeDataset(50, 4);
  const GpHyperparameters h{300.0, 0.8, 0.7};
  const GaussianProcess gp = makeGp(data, h);
  const DenseReference dense(data, h);
  Eigen::Vector3d gradient;
  const double value = gp.logMarginalLikelihood(&gradient);
  EXPECT_NEAR(value, dense.logLikelihood(), kDenseTolerance * std::abs(value));
  EXPECT_EQ(gp.logMarginalLikelihood(), value);

  const Eigen::Vector3d log_theta(std::log(h.signal_variance), std::log(h.length_scale),
                                  std::log(h.noise_variance));
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    shift(i) = kLogStep;
    const auto at = [&](const Eigen::Vector3d& l) {
      GaussianProcess copy = gp;
      copy.setHyperparameters({std::exp(l(0)), std::exp(l(1)), std::exp(l(2))});
      return copy.logMarginalLikelihood();
    };
    const double numeric = (at(log_theta + shift) - at(log_theta - shift)) / (2.0 * kLogStep);
    EXPECT_NEAR(gradient(i), numeric, kGradientTolerance * std::max(1.0, std::abs(numeric))) << i;
  }
}

// Draws a zero-mean GP sample with the given hyperparameters at `n` uniform points on
// [0, side]², via the Cholesky factor of κ(X, X), and adds N(0, σ_n²) noise.
Dataset drawFromPrior(const GpHyperparameters& h, int n, double side, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, side);
  std::normal_distribution<double> normal(0.0, 1.0);
  Dataset data;
  for (int i = 0; i < n; ++i) data.x.emplace_back(uniform(rng), uniform(rng));
  Eigen::MatrixXd k(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      k(i, j) = h.signal_variance * std::exp(-(data.x[i] - data.x[j]).squaredNorm() /
                                             (2.0 * h.length_scale * h.length_scale));
    }
  }
  k.diagonal().array() += 1e-8 * h.signal_variance;  // numerical jitter for the draw only
  const Eigen::MatrixXd chol = k.llt().matrixL();
  Eigen::VectorXd e(n);
  for (int i = 0; i < n; ++i) e(i) = normal(rng);
  const Eigen::VectorXd f = chol * e;
  for (int i = 0; i < n; ++i) data.z.push_back(f(i) + std::sqrt(h.noise_variance) * normal(rng));
  return data;
}

TEST(GaussianProcess, FitRecoversGeneratingHyperparameters) {
  // 300 points over a 12ℓ × 12ℓ square: ~140 independent patches, so s_f² is pinned to
  // ~12 % (one standard error) and ℓ better; σ_n² is identified only by close pairs.
  constexpr double kLengthTolerance = 0.25;  // relative
  constexpr double kSignalTolerance = 0.25;  // relative
  constexpr double kNoiseFactor = 2.0;       // within ×/÷ 2
  const GpHyperparameters truth{100.0, 1.0, 1.0};
  const Dataset data = drawFromPrior(truth, 300, 12.0, 11);
  GaussianProcess gp = makeGp(data, {400.0, 2.0, 0.1});  // deliberately off
  const GpFitReport report = gp.fitHyperparameters();
  SCOPED_TRACE(report.message);
  EXPECT_TRUE(report.converged);
  EXPECT_GT(report.iterations, 0);
  EXPECT_GT(report.final_log_likelihood, report.initial_log_likelihood);
  EXPECT_EQ(report.initial.length_scale, 2.0);
  EXPECT_EQ(report.fitted.length_scale, gp.hyperparameters().length_scale);
  EXPECT_NEAR(report.final_log_likelihood, gp.logMarginalLikelihood(), 1e-9);
  EXPECT_NEAR(gp.hyperparameters().length_scale, truth.length_scale,
              kLengthTolerance * truth.length_scale);
  EXPECT_NEAR(gp.hyperparameters().signal_variance, truth.signal_variance,
              kSignalTolerance * truth.signal_variance);
  EXPECT_GT(gp.hyperparameters().noise_variance, truth.noise_variance / kNoiseFactor);
  EXPECT_LT(gp.hyperparameters().noise_variance, truth.noise_variance * kNoiseFactor);
  // At the optimum the log-likelihood gradient vanishes (interior point).
  Eigen::Vector3d gradient;
  gp.logMarginalLikelihood(&gradient);
  EXPECT_LT(gradient.norm(), 1e-2 * 300);
  // The fitted GP was refactored: it matches a fresh GP with those hyperparameters.
  const GaussianProcess fresh = makeGp(data, gp.hyperparameters());
  EXPECT_NEAR(gp.predict({6.0, 6.0}).mean, fresh.predict({6.0, 6.0}).mean, 1e-7);
}

TEST(GaussianProcess, FitRespectsBounds) {
  const GpHyperparameters truth{100.0, 1.0, 1.0};
  const Dataset data = drawFromPrior(truth, 120, 8.0, 5);
  GaussianProcess gp = makeGp(data, truth);
  GpHyperparameterBounds bounds;
  bounds.upper.length_scale = 0.5;  // excludes the generating value
  const GpFitReport report = gp.fitHyperparameters(bounds);
  EXPECT_LE(gp.hyperparameters().length_scale, 0.5);
  EXPECT_GE(gp.hyperparameters().length_scale, bounds.lower.length_scale);
  EXPECT_GT(gp.hyperparameters().length_scale, 0.4);  // pushed against the upper bound
  EXPECT_TRUE(std::isfinite(report.final_log_likelihood));
}

TEST(GaussianProcess, FitRejectsTooFewSamplesAndBadBounds) {
  GaussianProcess gp;
  EXPECT_THROW(gp.fitHyperparameters(), std::invalid_argument);
  gp.addSample({0.0, 0.0}, 1.0);
  EXPECT_THROW(gp.fitHyperparameters(), std::invalid_argument);
  gp.addSample({1.0, 0.0}, 2.0);
  GpHyperparameterBounds inverted;
  inverted.lower.length_scale = 10.0;
  inverted.upper.length_scale = 1.0;
  EXPECT_THROW(gp.fitHyperparameters(inverted), std::invalid_argument);
  GpHyperparameterBounds non_positive;
  non_positive.lower.noise_variance = 0.0;
  EXPECT_THROW(gp.fitHyperparameters(non_positive), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
