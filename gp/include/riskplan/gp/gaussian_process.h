#pragma once
// Zero-mean Gaussian process over 2-D positions with a squared-exponential kernel
// (docs/math.md#gp-hazard), grown online one sample at a time.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "riskplan/gp/packed_lower_triangle.h"

namespace riskplan {

// κ(x, x') = s_f² exp(−|x − x'|²/(2ℓ²)); measurement noise σ_n².
struct GpHyperparameters {
  double signal_variance = 400.0;  // s_f², hazard units²
  double length_scale = 1.0;       // ℓ, m
  double noise_variance = 0.5;     // σ_n², hazard units²
};

// Box bounds for the marginal-likelihood fit, on the parameters themselves (the fit works
// in log space).
struct GpHyperparameterBounds {
  GpHyperparameters lower{1e-2, 0.05, 1e-4};
  GpHyperparameters upper{1e5, 50.0, 1e3};
};

// Latent posterior ĝ(x) | D ~ N(μ, σ²) (σ_n² not added: risk is about the hazard, not the
// reading) and its spatial gradients.
struct GpPrediction {
  double mean = 0.0;
  double variance = 0.0;
  double stddev = 0.0;  // sqrt(max(σ², floor)), never zero
  Eigen::Vector2d d_mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d d_variance = Eigen::Vector2d::Zero();
  Eigen::Vector2d d_stddev = Eigen::Vector2d::Zero();  // ∇σ²/(2σ)
};

struct GpFitReport {
  GpHyperparameters initial;
  GpHyperparameters fitted;
  double initial_log_likelihood = 0.0;
  double final_log_likelihood = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string message;
};

// Storage: the lower Cholesky factor L of K = κ(X, X) + σ_n² I is kept at its exact size in
// blocks of rows (packed_lower_triangle.h, docs/math.md#gp-hazard; no capacity doubling), so
// addSample costs O(n²) with no reallocation spike; a = K⁻¹z is kept current by triangular
// solves (K⁻¹ is never formed for queries).
// Const methods use only local scratch, so concurrent const calls from several threads are
// safe; any non-const call needs exclusive access.
class GaussianProcess {
 public:
  // Throws std::invalid_argument for non-positive or non-finite hyperparameters.
  explicit GaussianProcess(GpHyperparameters hyperparameters = {});

  // Appends one sample by an O(n²) Cholesky row update. Throws std::invalid_argument if the
  // position or value is NaN or infinite. See the .cpp for the near-singular policy.
  void addSample(const Eigen::Vector2d& position, double value);

  std::size_t numSamples() const;
  const std::vector<Eigen::Vector2d>& positions() const { return positions_; }
  const std::vector<double>& values() const { return values_; }
  // Innovation of each sample: z_i − μ_{i−1}(x_i), the reading minus the mean the GP predicted
  // there from the samples before it (docs/math.md#plan-check, forecast bias). Free: μ_{i−1}(x_i)
  // = l·w in the bordered append. Cleared by setHyperparameters (the old predictions no
  // longer belong to the model).
  const std::vector<double>& innovations() const { return innovations_; }
  // Its predictive variance σ²_{i−1}(x_i) + σ_n² (= d², the new pivot², also free).
  const std::vector<double>& innovationVariances() const { return innovation_variances_; }
  const GpHyperparameters& hyperparameters() const { return hyperparameters_; }

  // Replaces the hyperparameters and refactors K (O(n³)).
  void setHyperparameters(const GpHyperparameters& hyperparameters);

  // Posterior at x; gradients only when with_gradient (saves the J(x) products).
  GpPrediction predict(const Eigen::Vector2d& x, bool with_gradient = true) const;

  // μ(x) alone, O(n) (no triangular solve): bit-identical to predict(x).mean.
  double predictMean(const Eigen::Vector2d& x) const;

  // The spread μ(x) would have from the readings' noise alone, σ_n·‖K⁻¹k(x)‖ (μ = k(x)ᵀK⁻¹z
  // is linear in z): how far from zero the mean may stray where the field is zero
  // (docs/math.md#plan-check, "Evidence further on"). Two triangular solves, O(n²); 0 without data.
  double meanNoiseStddev(const Eigen::Vector2d& x) const;

  // predict(x, true) and gradientCovariance(x) in one pass: three vector triangular solves
  // (L⁻¹k, L⁻¹J) instead of the five the two separate calls take.
  GpPrediction predictWithGradientCovariance(const Eigen::Vector2d& x,
                                             Eigen::Matrix2d* gradient_covariance) const;

  // predict(x_k, with_gradient) at every x_k — and, with gradient_covariances non-null,
  // predictWithGradientCovariance — through one multi-right-hand-side triangular solve for all
  // points (docs/math.md#risk-batch): L is read once, not once per point. Equal to the
  // one-point calls up to rounding (the block products sum in another order).
  std::vector<GpPrediction> predictMany(
      const std::vector<Eigen::Vector2d>& xs, bool with_gradient,
      std::vector<Eigen::Matrix2d>* gradient_covariances = nullptr) const;

  // Cov[∂g/∂x | D] = (s_f²/ℓ²) I − J(x)ᵀ K⁻¹ J(x).
  Eigen::Matrix2d gradientCovariance(const Eigen::Vector2d& x) const;

  // log p(z | X, θ); if gradient is non-null it receives ∂/∂(log s_f², log ℓ, log σ_n²).
  double logMarginalLikelihood(Eigen::Vector3d* gradient_log_params = nullptr) const;

  // Maximises the log marginal likelihood over log-parameters within bounds
  // (Ceres GradientProblemSolver, L-BFGS), then refactors. Needs ≥ 2 samples. Runs from the
  // current hyperparameters and from a data-scaled start and keeps the better (see the .cpp).
  GpFitReport fitHyperparameters(const GpHyperparameterBounds& bounds = {});

  // Incremented on every change (sample, hyperparameters), so caches can tell.
  std::uint64_t revision() const { return revision_; }

  // Total diagonal jitter currently inside the factor (0 unless a near-singular K needed it;
  // see the .cpp), in hazard units².
  double addedJitter() const { return added_jitter_; }

  // Bytes held by the Cholesky factor: ≤ 8·(n + 32)(n + 64)/2 (docs/math.md#gp-hazard).
  std::size_t factorBytes() const { return chol_.allocatedBytes(); }

 private:
  // Rebuilds L, w and a from scratch for the current samples and hyperparameters (O(n³)).
  void refactor();
  // k(x) = [s_f² exp(−|x − x_i|²/(2ℓ²))]_i over the readings.
  Eigen::VectorXd kernelColumn(const Eigen::Vector2d& x) const;
  GpPrediction posterior(const Eigen::Vector2d& x, bool with_gradient,
                         Eigen::Matrix2d* gradient_covariance) const;
  Eigen::Index size() const { return static_cast<Eigen::Index>(positions_.size()); }

  GpHyperparameters hyperparameters_;
  std::vector<Eigen::Vector2d> positions_;
  std::vector<double> values_;
  std::vector<double> innovations_;
  std::vector<double> innovation_variances_;
  std::uint64_t revision_ = 0;

  detail::PackedLowerTriangle chol_;  // L, n rows
  std::vector<double> forward_;       // w = L⁻¹z, unchanged by an append except its new entry
  Eigen::VectorXd weights_;  // a = K⁻¹z = L⁻ᵀw, size n
  double added_jitter_ = 0.0;
};

}  // namespace riskplan
