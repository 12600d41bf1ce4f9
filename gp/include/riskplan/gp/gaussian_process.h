#pragma once
// Zero-mean Gaussian process over 2-D positions with a squared-exponential kernel
// (REFERENCE.md §6), grown online one sample at a time.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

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
  const GpHyperparameters& hyperparameters() const { return hyperparameters_; }

  // Replaces the hyperparameters and refactors K (O(n³)).
  void setHyperparameters(const GpHyperparameters& hyperparameters);

  // Posterior at x; gradients only when with_gradient (saves the J(x) products).
  GpPrediction predict(const Eigen::Vector2d& x, bool with_gradient = true) const;

  // Cov[∂g/∂x | D] = (s_f²/ℓ²) I − J(x)ᵀ K⁻¹ J(x).
  Eigen::Matrix2d gradientCovariance(const Eigen::Vector2d& x) const;

  // log p(z | X, θ); if gradient is non-null it receives ∂/∂(log s_f², log ℓ, log σ_n²).
  double logMarginalLikelihood(Eigen::Vector3d* gradient_log_params = nullptr) const;

  // Maximises the log marginal likelihood over log-parameters within bounds
  // (Ceres GradientProblemSolver, L-BFGS), then refactors. Needs ≥ 2 samples.
  GpFitReport fitHyperparameters(const GpHyperparameterBounds& bounds = {});

  // Incremented on every change (sample, hyperparameters), so caches can tell.
  std::uint64_t revision() const { return revision_; }

 private:
  // (implementation-defined members)
  GpHyperparameters hyperparameters_;
  std::vector<Eigen::Vector2d> positions_;
  std::vector<double> values_;
  std::uint64_t revision_ = 0;
};

}  // namespace riskplan
