#pragma once
// Ground-truth hazard used in simulation (docs/math.md#hazard-model) and its noisy sensor.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

namespace riskplan {

// One source of the Marchant et al. (2014) process, with the square the paper's equation
// dropped restored:
//   g_s(p) = k · exp(−((p₁ − c₁ − r sin 2πτ)/w₁)²) · exp(−((p₂ − c₂ − r cos 2πτ)/w₂)²),
// r = orbit_radius (1.5 in the paper). The peak, of height k, sits at peak().
struct HazardSource {
  double gain = 100.0;                           // k, hazard units
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // (c₁, c₂), m
  double width_x = 1.1;                          // w₁, m
  double width_y = 0.9;                          // w₂, m
  double phase = 0.0;                            // τ ∈ [0, 1]
  double orbit_radius = 1.5;                     // m

  Eigen::Vector2d peak() const;
};

// A field drawn from the GP model's own prior — zero mean, squared-exponential kernel
// k(p, p') = s_f² exp(−|p − p'|²/(2ℓ²)) — by M random Fourier features (docs/math.md#prior-sample):
//   g(p) = s_f √(2/M) Σ_m cos(ω_m·p + b_m),  ω_m ~ N(0, ℓ⁻² I),  b_m ~ U[0, 2π),
// whose covariance is the kernel up to O(1/√M). The well-specified case of the hazard model:
// what cautious mode's guarantee is stated for.
struct PriorSampleHazard {
  double signal_variance = 400.0;  // s_f², hazard units²
  double length_scale = 1.0;       // ℓ, m
  int features = 500;              // M
  std::uint64_t seed = 0;          // the draw (ω, b) from a seeded 64-bit Mersenne Twister
};

// g(p) = Σ_s g_s(p) (+ the prior sample, when there is one). Throws std::invalid_argument for
// non-positive widths or a phase outside [0, 1], and for a prior sample with s_f² < 0, ℓ ≤ 0
// or M < 1.
class HazardField {
 public:
  HazardField() = default;
  explicit HazardField(std::vector<HazardSource> sources,
                       std::optional<PriorSampleHazard> prior_sample = std::nullopt);

  // Value at p; if gradient is non-null it receives ∇g(p).
  double value(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;
  const std::vector<HazardSource>& sources() const { return sources_; }
  const std::optional<PriorSampleHazard>& priorSample() const { return prior_sample_; }

 private:
  std::vector<HazardSource> sources_;
  std::optional<PriorSampleHazard> prior_sample_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> frequencies_;  // ω_m per row, rad/m
  Eigen::VectorXd phases_;                                // b_m, rad
  double feature_amplitude_ = 0.0;                        // s_f √(2/M)
};

// z = g(p) + ε, ε ~ N(0, σ_n²), from a seeded 64-bit Mersenne Twister so that the same seed
// gives the same readings. σ_n² in hazard units². Not thread-safe: measure advances the RNG.
class HazardSensor {
 public:
  // Throws std::invalid_argument for a negative or non-finite noise variance.
  HazardSensor(HazardField field, double noise_variance, std::uint64_t seed);
  // Throws std::invalid_argument for a non-finite position.
  double measure(const Eigen::Vector2d& p);
  const HazardField& field() const { return field_; }
  double noiseVariance() const { return noise_variance_; }

 private:
  HazardField field_;
  double noise_variance_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
};

}  // namespace riskplan
