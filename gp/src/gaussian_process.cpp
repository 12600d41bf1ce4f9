#include "riskplan/core/format.h"
#include "riskplan/gp/gaussian_process.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace riskplan {
namespace {

constexpr double kLogTwoPi = 1.83787706640934548356065947281123527;

// σ² is floored at kVarianceFloorFraction·s_f² before the square root, so σ > 0 and ∇σ² / (2σ)
// stays finite at the data, where round-off can drive s_f² − |L⁻¹k|² to zero or below.
constexpr double kVarianceFloorFraction = 1e-12;

// Smallest accepted Cholesky pivot, as a fraction of κ(x, x) + σ_n² = s_f² + σ_n². Cancellation
// in d² = s_f² + σ_n² − l·l is of order n·ε·s_f² (≈ 1e-13 relative at n = 500), so a pivot below
// this is round-off, not information. Both the append and the refactor apply it (see below).
constexpr double kMinPivotFraction = 1e-9;

// refactor(): if K is not numerically positive definite (LLT fails or a pivot² falls below
// kMinPivotFraction·(s_f² + σ_n²)), retry with K + δI, δ starting at that same floor and
// growing ×10 up to kMaxJitterAttempts times.
constexpr int kMaxJitterAttempts = 12;

void validateHyperparameters(const GpHyperparameters& h, const std::string& where) {
  const auto check = [&where](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(where + ": " + name + " must be positive and finite, got " +
                                  formatNumber(value));
    }
  };
  check(h.signal_variance, "signal_variance");
  check(h.length_scale, "length_scale");
  check(h.noise_variance, "noise_variance");
}

Eigen::MatrixXd kernelMatrix(const std::vector<Eigen::Vector2d>& positions,
                             const GpHyperparameters& h) {
  const Eigen::Index n = static_cast<Eigen::Index>(positions.size());
  const double half_inv_l2 = 0.5 / (h.length_scale * h.length_scale);
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    k(j, j) = h.signal_variance + h.noise_variance;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double r2 = (positions[i] - positions[j]).squaredNorm();
      k(i, j) = h.signal_variance * std::exp(-half_inv_l2 * r2);
      k(j, i) = k(i, j);
    }
  }
  return k;
}

// log p(z | X, θ) = −½ zᵀa − Σ log L_ii − (n/2) log 2π, with a = K⁻¹z and K = L Lᵀ.
// Gradient (Rasmussen & Williams eq. 5.9): ∂/∂θ = ½ tr((a aᵀ − K⁻¹) ∂K/∂θ), with
//   ∂K/∂log s_f² = κ,  ∂K/∂log ℓ = κ ⊙ r²/ℓ²,  ∂K/∂log σ_n² = σ_n² I.
// The trace needs K⁻¹ itself; it is built from L as L⁻ᵀL⁻¹ here only, never for queries.
double logLikelihoodFromFactor(const Eigen::Ref<const Eigen::MatrixXd>& chol,
                               const Eigen::VectorXd& a, const std::vector<Eigen::Vector2d>& x,
                               const std::vector<double>& z, const GpHyperparameters& h,
                               Eigen::Vector3d* gradient) {
  const Eigen::Index n = chol.rows();
  const Eigen::Map<const Eigen::VectorXd> values(z.data(), n);
  const double value = -0.5 * values.dot(a) - chol.diagonal().array().log().sum() -
                       0.5 * static_cast<double>(n) * kLogTwoPi;
  if (gradient == nullptr) return value;

  Eigen::MatrixXd chol_inv = Eigen::MatrixXd::Identity(n, n);
  chol.triangularView<Eigen::Lower>().solveInPlace(chol_inv);
  Eigen::MatrixXd k_inv = Eigen::MatrixXd::Zero(n, n);
  k_inv.selfadjointView<Eigen::Lower>().rankUpdate(chol_inv.transpose());  // lower half only

  const double inv_l2 = 1.0 / (h.length_scale * h.length_scale);
  double d_signal = 0.0;
  double d_length = 0.0;
  double d_noise = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double m_jj = a(j) * a(j) - k_inv(j, j);
    d_signal += m_jj * h.signal_variance;
    d_noise += m_jj * h.noise_variance;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double r2_over_l2 = (x[i] - x[j]).squaredNorm() * inv_l2;
      const double kappa = h.signal_variance * std::exp(-0.5 * r2_over_l2);
      const double m_ij = 2.0 * (a(i) * a(j) - k_inv(i, j));  // both (i, j) and (j, i)
      d_signal += m_ij * kappa;
      d_length += m_ij * kappa * r2_over_l2;
    }
  }
  *gradient = 0.5 * Eigen::Vector3d(d_signal, d_length, d_noise);
  return value;
}

// Bounds are enforced by a smooth map of an unconstrained u ∈ R³:
//   log θ_i = lo_i + (hi_i − lo_i)·s(u_i),  s(u) = 1/(1 + e^{−u}),
// so L-BFGS runs unconstrained and every iterate is strictly inside the box (a bound is only
// approached asymptotically). Order: (s_f², ℓ, σ_n²).
class BoundedLogParameters {
 public:
  explicit BoundedLogParameters(const GpHyperparameterBounds& bounds) {
    lower_ << std::log(bounds.lower.signal_variance), std::log(bounds.lower.length_scale),
        std::log(bounds.lower.noise_variance);
    upper_ << std::log(bounds.upper.signal_variance), std::log(bounds.upper.length_scale),
        std::log(bounds.upper.noise_variance);
  }

  GpHyperparameters toHyperparameters(const double* u, Eigen::Vector3d* d_log_theta_d_u) const {
    Eigen::Vector3d log_theta;
    for (int i = 0; i < 3; ++i) {
      const double s = 1.0 / (1.0 + std::exp(-u[i]));
      log_theta(i) = lower_(i) + (upper_(i) - lower_(i)) * s;
      if (d_log_theta_d_u != nullptr) (*d_log_theta_d_u)(i) = (upper_(i) - lower_(i)) * s * (1 - s);
    }
    return {std::exp(log_theta(0)), std::exp(log_theta(1)), std::exp(log_theta(2))};
  }

  // Inverse map; the fraction is kept within [kEdge, 1 − kEdge] so a start on (or outside) a
  // bound does not begin where the sigmoid is flat.
  Eigen::Vector3d toUnconstrained(const GpHyperparameters& h) const {
    constexpr double kEdge = 1e-3;
    const Eigen::Vector3d log_theta(std::log(h.signal_variance), std::log(h.length_scale),
                                    std::log(h.noise_variance));
    Eigen::Vector3d u;
    for (int i = 0; i < 3; ++i) {
      const double fraction =
          std::clamp((log_theta(i) - lower_(i)) / (upper_(i) - lower_(i)), kEdge, 1.0 - kEdge);
      u(i) = std::log(fraction / (1.0 - fraction));
    }
    return u;
  }

 private:
  Eigen::Vector3d lower_;
  Eigen::Vector3d upper_;
};

// −log p(z | X, θ(u)) and its gradient in u, each evaluation factorising K from scratch.
class NegativeLogLikelihood final : public ceres::FirstOrderFunction {
 public:
  NegativeLogLikelihood(const std::vector<Eigen::Vector2d>& x, const std::vector<double>& z,
                        const BoundedLogParameters& map)
      : x_(x), z_(z), map_(map) {}

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    Eigen::Vector3d d_log_theta_d_u;
    const GpHyperparameters h = map_.toHyperparameters(u, &d_log_theta_d_u);
    const Eigen::LLT<Eigen::MatrixXd> llt(kernelMatrix(x_, h));
    if (llt.info() != Eigen::Success) return false;  // line search backs off
    const Eigen::Map<const Eigen::VectorXd> values(z_.data(), static_cast<Eigen::Index>(z_.size()));
    const Eigen::VectorXd a = llt.solve(values);
    const Eigen::MatrixXd chol = llt.matrixL();
    Eigen::Vector3d d_log_p;
    const double log_p =
        logLikelihoodFromFactor(chol, a, x_, z_, h, gradient != nullptr ? &d_log_p : nullptr);
    if (!std::isfinite(log_p)) return false;
    *cost = -log_p;
    if (gradient != nullptr) {
      for (int i = 0; i < 3; ++i) gradient[i] = -d_log_p(i) * d_log_theta_d_u(i);
    }
    return true;
  }

  int NumParameters() const override { return 3; }

 private:
  const std::vector<Eigen::Vector2d>& x_;
  const std::vector<double>& z_;
  const BoundedLogParameters& map_;
};

}  // namespace

GaussianProcess::GaussianProcess(GpHyperparameters hyperparameters)
    : hyperparameters_(hyperparameters) {
  validateHyperparameters(hyperparameters_, "GaussianProcess");
}

std::size_t GaussianProcess::numSamples() const { return positions_.size(); }

// Bordered Cholesky append. With k* = k(x*), l = L⁻¹k* and d² = κ(x*, x*) + σ_n² − l·l,
//   L ← [[L, 0], [lᵀ, d]],   w ← [w; (z* − l·w)/d],   a = L⁻ᵀw,
// which is O(n²): two triangular solves and the kernel column.
//
// Near-singular policy: in exact arithmetic d² ≥ σ_n² > 0 (d² − σ_n² is the Schur complement
// of the positive semidefinite κ(X ∪ x*, X ∪ x*)), but for a duplicate or near-duplicate sample
// with σ_n² ≪ s_f² cancellation can leave a computed d² that is tiny, zero or negative, and a
// pivot that small amplifies round-off through every later solve. If
//   d² < d²_min = max(σ_n², kMinPivotFraction·(s_f² + σ_n²)),
// we set d² = d²_min: jitter δ = d²_min − d² on the new sample's own diagonal entry only, i.e. this
// one reading is treated as slightly noisier. L stays an exact factor of K + δ e eᵀ, the append
// stays O(n²) (no refactor), and for ordinary data (σ_n² well above the floor) the floor only
// corrects round-off, since d² ≥ σ_n² holds exactly. δ accumulates in addedJitter().
void GaussianProcess::addSample(const Eigen::Vector2d& position, double value) {
  if (!position.allFinite()) {
    throw std::invalid_argument("GaussianProcess::addSample: position must be finite, got (" +
                                formatNumber(position.x()) + ", " + formatNumber(position.y()) +
                                ")");
  }
  if (!std::isfinite(value)) {
    throw std::invalid_argument("GaussianProcess::addSample: value must be finite, got " +
                                formatNumber(value));
  }
  const Eigen::Index n = size();

  const GpHyperparameters& h = hyperparameters_;
  const double half_inv_l2 = 0.5 / (h.length_scale * h.length_scale);
  Eigen::VectorXd l(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    l(i) = h.signal_variance * std::exp(-half_inv_l2 * (position - positions_[i]).squaredNorm());
  }
  chol_.solveInPlace(l);

  const double min_d2 =
      std::max(h.noise_variance, kMinPivotFraction * (h.signal_variance + h.noise_variance));
  double d2 = h.signal_variance + h.noise_variance - l.squaredNorm();
  if (!(d2 >= min_d2)) {
    added_jitter_ += min_d2 - d2;
    d2 = min_d2;
  }
  const double d = std::sqrt(d2);
  const Eigen::Map<const Eigen::VectorXd> forward(forward_.data(), n);
  const double innovation = value - l.dot(forward);  // l·w = k*ᵀK⁻¹z = μ(x*) before the append
  forward_.push_back(innovation / d);
  innovations_.push_back(innovation);
  innovation_variances_.push_back(d2);
  chol_.appendRow(l, d);

  positions_.push_back(position);
  values_.push_back(value);
  weights_ = Eigen::Map<const Eigen::VectorXd>(forward_.data(), n + 1);
  chol_.transposeSolveInPlace(weights_);
  ++revision_;
}

void GaussianProcess::setHyperparameters(const GpHyperparameters& hyperparameters) {
  validateHyperparameters(hyperparameters, "GaussianProcess::setHyperparameters");
  hyperparameters_ = hyperparameters;
  innovations_.clear();
  innovation_variances_.clear();
  refactor();
  ++revision_;
}

void GaussianProcess::refactor() {
  const Eigen::Index n = size();
  added_jitter_ = 0.0;
  weights_.resize(n);
  chol_.clear();
  forward_.clear();
  if (n == 0) return;

  Eigen::MatrixXd k = kernelMatrix(positions_, hyperparameters_);
  const double min_pivot =
      kMinPivotFraction * (hyperparameters_.signal_variance + hyperparameters_.noise_variance);
  const auto acceptable = [min_pivot](const Eigen::LLT<Eigen::MatrixXd>& factor) {
    if (factor.info() != Eigen::Success) return false;
    const auto& lower = factor.matrixLLT();
    return (lower.diagonal().array().square() >= min_pivot).all();
  };
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  double jitter = min_pivot;
  for (int attempt = 0; !acceptable(llt); ++attempt) {
    if (attempt == kMaxJitterAttempts) {
      throw std::runtime_error(
          "GaussianProcess: kernel matrix not positive definite even with "
          "jitter " +
          formatNumber(added_jitter_));
    }
    k.diagonal().array() += jitter - added_jitter_;
    added_jitter_ = jitter;
    llt.compute(k);
    jitter *= 10.0;
  }
  chol_.assign(llt.matrixLLT());  // its lower triangle is L

  forward_ = values_;
  Eigen::Map<Eigen::VectorXd> forward(forward_.data(), n);
  chol_.solveInPlace(forward);
  weights_ = forward;
  chol_.transposeSolveInPlace(weights_);
}

namespace {

// σ² clipped at 0, σ from the floored variance, ∇σ = ∇σ²/(2σ); shared by the one-point and
// the batched posterior so both finish identically.
void finishPrediction(double raw_variance, double variance_floor, bool with_gradient,
                      GpPrediction& out) {
  out.variance = std::max(raw_variance, 0.0);
  out.stddev = std::sqrt(std::max(raw_variance, variance_floor));
  if (with_gradient) {
    out.d_stddev = out.d_variance / (2.0 * out.stddev);
  } else {
    out.d_mean.setZero();
  }
}

}  // namespace

// With k = k(x), J = J(x) (n×2, rows ∂κ(x_i, x)/∂x), v = L⁻¹k and u = L⁻ᵀv = K⁻¹k:
//   μ = kᵀa, ∇μ = Jᵀa, σ² = s_f² − v·v, ∇σ² = −2 Jᵀu.
// The gradient therefore costs one extra single-vector triangular solve (u), cheaper than
// solving V = L⁻¹J (two). Cov[∂g/∂x] needs V anyway, and then ∇σ² = −2 Vᵀv comes free:
//   Cov[∂g/∂x] = (s_f²/ℓ²) I − VᵀV.
// Each right-hand side is solved as its own vector: Eigen's blocked multi-column solver is
// several times slower for 2–3 columns. All scratch is local, so concurrent const calls are
// safe.
GpPrediction GaussianProcess::posterior(const Eigen::Vector2d& x, bool with_gradient,
                                        Eigen::Matrix2d* gradient_covariance) const {
  const GpHyperparameters& h = hyperparameters_;
  const double inv_l2 = 1.0 / (h.length_scale * h.length_scale);
  const double variance_floor = kVarianceFloorFraction * h.signal_variance;
  const Eigen::Index n = size();
  const bool need_jacobian = with_gradient || gradient_covariance != nullptr;

  GpPrediction out;
  double raw_variance = h.signal_variance;
  if (n == 0) {
    if (gradient_covariance != nullptr) {
      *gradient_covariance = h.signal_variance * inv_l2 * Eigen::Matrix2d::Identity();
    }
  } else {
    const detail::PackedLowerTriangle& chol = chol_;
    Eigen::VectorXd v(n);
    Eigen::Matrix<double, Eigen::Dynamic, 2> jacobian(need_jacobian ? n : 0, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d offset = x - positions_[i];
      const double kappa = h.signal_variance * std::exp(-0.5 * inv_l2 * offset.squaredNorm());
      v(i) = kappa;
      if (need_jacobian) jacobian.row(i) = (-kappa * inv_l2) * offset.transpose();
    }
    out.mean = v.dot(weights_);
    if (need_jacobian) out.d_mean = jacobian.transpose() * weights_;
    chol.solveInPlace(v);
    raw_variance = h.signal_variance - v.squaredNorm();
    if (gradient_covariance != nullptr) {
      chol.solveInPlace(jacobian.col(0));  // jacobian ← V = L⁻¹J
      chol.solveInPlace(jacobian.col(1));
      *gradient_covariance = h.signal_variance * inv_l2 * Eigen::Matrix2d::Identity() -
                             jacobian.transpose() * jacobian;
      if (with_gradient) out.d_variance = -2.0 * jacobian.transpose() * v;
    } else if (with_gradient) {
      chol.transposeSolveInPlace(v);  // v ← u = K⁻¹k
      out.d_variance = -2.0 * jacobian.transpose() * v;
    }
  }
  finishPrediction(raw_variance, variance_floor, with_gradient, out);
  return out;
}

std::vector<GpPrediction> GaussianProcess::predictMany(
    const std::vector<Eigen::Vector2d>& xs, bool with_gradient,
    std::vector<Eigen::Matrix2d>* gradient_covariances) const {
  const Eigen::Index n = size();
  const Eigen::Index m = static_cast<Eigen::Index>(xs.size());
  std::vector<GpPrediction> out(xs.size());
  if (gradient_covariances != nullptr) gradient_covariances->resize(xs.size());
  if (n == 0) {  // the prior: nothing to batch
    for (std::size_t k = 0; k < xs.size(); ++k) {
      out[k] = posterior(xs[k], with_gradient,
                         gradient_covariances != nullptr ? &(*gradient_covariances)[k] : nullptr);
    }
    return out;
  }
  const GpHyperparameters& h = hyperparameters_;
  const double inv_l2 = 1.0 / (h.length_scale * h.length_scale);
  const double variance_floor = kVarianceFloorFraction * h.signal_variance;
  const bool covariance = gradient_covariances != nullptr;

  // Right-hand sides, one solve for all: columns [0, m) are k(x_k); with the covariance,
  // columns m + 2k and m + 2k + 1 are J(x_k) = ∂k/∂x (docs/math.md#risk-batch).
  Eigen::MatrixXd rhs(n, covariance ? 3 * m : m);
  for (Eigen::Index k = 0; k < m; ++k) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d offset = xs[static_cast<std::size_t>(k)] - positions_[i];
      const double kappa = h.signal_variance * std::exp(-0.5 * inv_l2 * offset.squaredNorm());
      rhs(i, k) = kappa;
      if (covariance) {
        rhs(i, m + 2 * k) = -kappa * inv_l2 * offset.x();
        rhs(i, m + 2 * k + 1) = -kappa * inv_l2 * offset.y();
      }
    }
  }
  // Σᵢ cᵢ ∂k(x_k)ᵢ/∂x = −Σᵢ cᵢ κᵢ (x_k − Xᵢ)/ℓ², from the kernel column (before the solve).
  const auto kernelGradientProduct = [&](const Eigen::MatrixXd& kernel, Eigen::Index k,
                                         const auto& c) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      sum += (c(i) * kernel(i, k)) * (xs[static_cast<std::size_t>(k)] - positions_[i]);
    }
    return Eigen::Vector2d(-inv_l2 * sum);
  };
  Eigen::MatrixXd kernel;
  if (with_gradient && !covariance) kernel = rhs;  // d_variance needs k after the solve
  for (Eigen::Index k = 0; k < m; ++k) {
    GpPrediction& p = out[static_cast<std::size_t>(k)];
    p.mean = rhs.col(k).dot(weights_);
    if (with_gradient) {
      p.d_mean = covariance ? Eigen::Vector2d(rhs.middleCols(m + 2 * k, 2).transpose() * weights_)
                            : kernelGradientProduct(rhs, k, weights_);
    }
  }
  chol_.solveColumnsInPlace(rhs);  // V = L⁻¹[k | J]
  std::vector<double> raw_variance(xs.size());
  for (Eigen::Index k = 0; k < m; ++k) {
    raw_variance[static_cast<std::size_t>(k)] = h.signal_variance - rhs.col(k).squaredNorm();
  }
  if (covariance) {
    for (Eigen::Index k = 0; k < m; ++k) {
      const auto v_jacobian = rhs.middleCols(m + 2 * k, 2);
      (*gradient_covariances)[static_cast<std::size_t>(k)] =
          h.signal_variance * inv_l2 * Eigen::Matrix2d::Identity() -
          v_jacobian.transpose() * v_jacobian;
      if (with_gradient) {
        out[static_cast<std::size_t>(k)].d_variance = -2.0 * v_jacobian.transpose() * rhs.col(k);
      }
    }
  } else if (with_gradient) {
    chol_.transposeSolveColumnsInPlace(rhs);  // U = K⁻¹k
    for (Eigen::Index k = 0; k < m; ++k) {
      out[static_cast<std::size_t>(k)].d_variance =
          -2.0 * kernelGradientProduct(kernel, k, rhs.col(k));
    }
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    finishPrediction(raw_variance[static_cast<std::size_t>(k)], variance_floor, with_gradient,
                     out[static_cast<std::size_t>(k)]);
  }
  return out;
}

GpPrediction GaussianProcess::predict(const Eigen::Vector2d& x, bool with_gradient) const {
  return posterior(x, with_gradient, nullptr);
}

Eigen::VectorXd GaussianProcess::kernelColumn(const Eigen::Vector2d& x) const {
  const GpHyperparameters& h = hyperparameters_;
  const double inv_l2 = 1.0 / (h.length_scale * h.length_scale);
  Eigen::VectorXd k(size());
  for (Eigen::Index i = 0; i < size(); ++i) {
    const Eigen::Vector2d offset = x - positions_[i];
    k(i) = h.signal_variance * std::exp(-0.5 * inv_l2 * offset.squaredNorm());
  }
  return k;
}

double GaussianProcess::predictMean(const Eigen::Vector2d& x) const {
  // The same k(x) and the same dot product as posterior(), so the same bits.
  if (size() == 0) return 0.0;
  return kernelColumn(x).dot(weights_);
}

double GaussianProcess::meanNoiseStddev(const Eigen::Vector2d& x) const {
  if (size() == 0) return 0.0;
  Eigen::VectorXd w = kernelColumn(x);
  chol_.solveInPlace(w);           // L⁻¹k
  chol_.transposeSolveInPlace(w);  // K⁻¹k: the weights of μ(x) on the readings
  return std::sqrt(hyperparameters_.noise_variance) * w.norm();
}

GpPrediction GaussianProcess::predictWithGradientCovariance(
    const Eigen::Vector2d& x, Eigen::Matrix2d* gradient_covariance) const {
  return posterior(x, true, gradient_covariance);
}

Eigen::Matrix2d GaussianProcess::gradientCovariance(const Eigen::Vector2d& x) const {
  Eigen::Matrix2d covariance;
  posterior(x, false, &covariance);
  return covariance;
}

double GaussianProcess::logMarginalLikelihood(Eigen::Vector3d* gradient_log_params) const {
  const Eigen::Index n = size();
  if (n == 0) {
    if (gradient_log_params != nullptr) gradient_log_params->setZero();
    return 0.0;
  }
  return logLikelihoodFromFactor(chol_.toDense(), weights_, positions_, values_,
                                 hyperparameters_, gradient_log_params);
}

GpFitReport GaussianProcess::fitHyperparameters(const GpHyperparameterBounds& bounds) {
  if (positions_.size() < 2) {
    throw std::invalid_argument(
        "GaussianProcess::fitHyperparameters: needs at least 2 samples, have " +
        std::to_string(positions_.size()));
  }
  validateHyperparameters(bounds.lower, "GaussianProcess::fitHyperparameters: lower bound");
  validateHyperparameters(bounds.upper, "GaussianProcess::fitHyperparameters: upper bound");
  if (!(bounds.lower.signal_variance < bounds.upper.signal_variance) ||
      !(bounds.lower.length_scale < bounds.upper.length_scale) ||
      !(bounds.lower.noise_variance < bounds.upper.noise_variance)) {
    throw std::invalid_argument(
        "GaussianProcess::fitHyperparameters: every lower bound must be below its upper bound");
  }

  GpFitReport report;
  report.initial = hyperparameters_;
  report.initial_log_likelihood = logMarginalLikelihood();

  // Two starts, keeping the better optimum: the current hyperparameters (the warm start that
  // online refits want) and one scaled to the data, s_f² = mean(z²), σ_n² = 10⁻² mean(z²)
  // (E[z²] = s_f² + σ_n² under the zero-mean prior), ℓ unchanged. A poor warm start alone
  // can end in the "all noise" local optimum (s_f² → lower bound, σ_n² ≈ mean(z²)).
  const Eigen::Map<const Eigen::VectorXd> values(values_.data(), size());
  const double mean_square = std::max(values.squaredNorm() / static_cast<double>(size()),
                                      std::numeric_limits<double>::min());
  const GpHyperparameters data_start{mean_square, hyperparameters_.length_scale,
                                     1e-2 * mean_square};

  const BoundedLogParameters map(bounds);
  ceres::GradientProblem problem(new NegativeLogLikelihood(positions_, values_, map));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-10;
  options.gradient_tolerance = 1e-10;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;

  bool have_solution = false;
  Eigen::Vector3d best_u;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const GpHyperparameters& start : {hyperparameters_, data_start}) {
    Eigen::Vector3d u = map.toUnconstrained(start);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, u.data(), &summary);
    report.iterations +=
        static_cast<int>(summary.iterations.empty() ? 0 : summary.iterations.size() - 1);
    if (!summary.IsSolutionUsable() || !u.allFinite() || !(summary.final_cost < best_cost)) {
      continue;
    }
    have_solution = true;
    best_u = u;
    best_cost = summary.final_cost;
    report.converged = summary.termination_type == ceres::CONVERGENCE;
    report.message = summary.message;
  }
  if (have_solution) {
    hyperparameters_ = map.toHyperparameters(best_u.data(), nullptr);
    innovations_.clear();
    innovation_variances_.clear();
    refactor();
    ++revision_;
  } else {
    report.message = "no usable solution; hyperparameters unchanged";
  }
  report.fitted = hyperparameters_;
  report.final_log_likelihood = logMarginalLikelihood();
  return report;
}

}  // namespace riskplan
