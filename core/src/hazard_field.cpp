#include "riskplan/core/format.h"
#include "riskplan/core/hazard_field.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

void validateSource(const HazardSource& source, std::size_t index) {
  const std::string where = "HazardField: source " + std::to_string(index) + ": ";
  if (!std::isfinite(source.gain)) {
    throw std::invalid_argument(where + "gain must be finite, got " + formatNumber(source.gain));
  }
  if (!source.centre.allFinite()) {
    throw std::invalid_argument(where + "centre must be finite");
  }
  if (!(source.width_x > 0.0) || !std::isfinite(source.width_x)) {
    throw std::invalid_argument(where + "width_x must be positive and finite, got " +
                                formatNumber(source.width_x));
  }
  if (!(source.width_y > 0.0) || !std::isfinite(source.width_y)) {
    throw std::invalid_argument(where + "width_y must be positive and finite, got " +
                                formatNumber(source.width_y));
  }
  if (!(source.phase >= 0.0 && source.phase <= 1.0)) {
    throw std::invalid_argument(where + "phase must lie in [0, 1], got " +
                                formatNumber(source.phase));
  }
  if (!std::isfinite(source.orbit_radius)) {
    throw std::invalid_argument(where + "orbit_radius must be finite, got " +
                                formatNumber(source.orbit_radius));
  }
}

}  // namespace

// The peak of g_s sits where both exponents vanish: p = c + r (sin 2πτ, cos 2πτ).
Eigen::Vector2d HazardSource::peak() const {
  const double angle = kTwoPi * phase;
  return centre + orbit_radius * Eigen::Vector2d(std::sin(angle), std::cos(angle));
}

HazardField::HazardField(std::vector<HazardSource> sources,
                         std::optional<PriorSampleHazard> prior_sample)
    : sources_(std::move(sources)), prior_sample_(std::move(prior_sample)) {
  for (std::size_t i = 0; i < sources_.size(); ++i) validateSource(sources_[i], i);
  if (!prior_sample_) return;
  const PriorSampleHazard& ps = *prior_sample_;
  if (!(ps.signal_variance >= 0.0) || !std::isfinite(ps.signal_variance)) {
    throw std::invalid_argument("HazardField: prior sample signal_variance must be finite and >= 0, got " +
                                formatNumber(ps.signal_variance));
  }
  if (!(ps.length_scale > 0.0) || !std::isfinite(ps.length_scale)) {
    throw std::invalid_argument("HazardField: prior sample length_scale must be positive, got " +
                                formatNumber(ps.length_scale));
  }
  if (ps.features < 1) {
    throw std::invalid_argument("HazardField: prior sample needs at least one feature, got " +
                                std::to_string(ps.features));
  }
  // The spectral density of the SE kernel is N(0, ℓ⁻² I) (Bochner), so
  // E[g(p) g(p')] = s_f² E[cos(ω·(p − p'))] = k(p, p') (docs/math.md#prior-sample).
  std::mt19937_64 rng(ps.seed);
  std::normal_distribution<double> normal(0.0, 1.0 / ps.length_scale);
  std::uniform_real_distribution<double> uniform(0.0, kTwoPi);
  frequencies_.resize(ps.features, 2);
  phases_.resize(ps.features);
  for (int m = 0; m < ps.features; ++m) {
    frequencies_(m, 0) = normal(rng);
    frequencies_(m, 1) = normal(rng);
    phases_[m] = uniform(rng);
  }
  feature_amplitude_ = std::sqrt(ps.signal_variance * 2.0 / ps.features);
}

// g_s = k exp(−(dx/w₁)²) exp(−(dy/w₂)²) with (dx, dy) = p − peak, so
// ∇g_s = g_s · (−2 dx/w₁², −2 dy/w₂²).
double HazardField::value(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  double total = 0.0;
  if (gradient != nullptr) gradient->setZero();
  for (const HazardSource& source : sources_) {
    const Eigen::Vector2d offset = p - source.peak();
    const double ux = offset.x() / source.width_x;
    const double uy = offset.y() / source.width_y;
    const double g = source.gain * std::exp(-(ux * ux + uy * uy));
    total += g;
    if (gradient != nullptr) {
      gradient->x() += -2.0 * g * ux / source.width_x;
      gradient->y() += -2.0 * g * uy / source.width_y;
    }
  }
  if (prior_sample_) {  // a Σ_m cos(ω_m·p + b_m), ∇ = −a Σ_m sin(ω_m·p + b_m) ω_m
    const Eigen::VectorXd angles = frequencies_ * p + phases_;
    total += feature_amplitude_ * angles.array().cos().sum();
    if (gradient != nullptr) {
      *gradient -= feature_amplitude_ * (frequencies_.transpose() * angles.array().sin().matrix());
    }
  }
  return total;
}

HazardSensor::HazardSensor(HazardField field, double noise_variance, std::uint64_t seed)
    : field_(std::move(field)), noise_variance_(noise_variance), rng_(seed) {
  if (!(noise_variance >= 0.0) || !std::isfinite(noise_variance)) {
    throw std::invalid_argument("HazardSensor: noise_variance must be finite and >= 0, got " +
                                formatNumber(noise_variance));
  }
}

double HazardSensor::measure(const Eigen::Vector2d& p) {
  if (!p.allFinite()) {
    throw std::invalid_argument("HazardSensor::measure: position must be finite, got (" +
                                formatNumber(p.x()) + ", " + formatNumber(p.y()) + ")");
  }
  return field_.value(p) + std::sqrt(noise_variance_) * unit_normal_(rng_);
}

}  // namespace riskplan
