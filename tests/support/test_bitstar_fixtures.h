#pragma once
// Shared scenes for the BIT* tests: the paper's experiment 1 (10 × 10 m obstacle-free area,
// start (1, 1), goal (9, 9), α = 30, CVaR β = 0.05, γ = 0.1, σ_n² = 0.5) and GPs filled by hand.

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {
namespace bitstar_test {

constexpr double kAlpha = 30.0;
constexpr double kBeta = 0.05;
constexpr double kGamma = 0.1;
constexpr double kNoiseVariance = 0.5;
constexpr double kRobotRadius = 0.2;  // m
const Eigen::Vector2d kStart(1.0, 1.0);
const Eigen::Vector2d kGoal(9.0, 9.0);

inline GpHyperparameters experimentHyperparameters() {
  return {400.0, 1.0, kNoiseVariance};  // s_f² (σ_prior = 20), ℓ = 1 m, σ_n²
}

inline RiskCostParameters experimentRiskParameters() {
  RiskCostParameters p;
  p.metric = RiskMetricKind::kConditionalValueAtRisk;
  p.beta = kBeta;
  p.alpha = kAlpha;
  p.gamma = kGamma;
  return p;
}

// 10 × 10 m at 0.1 m, optionally with occupied rectangles.
inline World makeOpenWorld(const std::vector<RectangleObstacle>& boxes = {}) {
  ObstacleSet obstacles;
  obstacles.rectangles = boxes;
  return makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.1, 100, 100));
}

inline RobotModel pointRobot() { return RobotModel(RobotType::kPoint, {{kRobotRadius, {0, 0}}}); }

// A source (docs/math.md#hazard-model, k = 100, w = (1.1, 0.9)) whose peak is at `peak`
// (phase 0: the peak sits 1.5 m above the orbit centre).
inline HazardSource sourceWithPeakAt(const Eigen::Vector2d& peak) {
  HazardSource s;
  s.gain = 100.0;
  s.phase = 0.0;
  s.centre = peak - Eigen::Vector2d(0.0, s.orbit_radius);
  return s;
}

// Experiment 1: two sources 0.71 m either side of the start–goal diagonal, so the straight line
// sees up to g ≈ 61 > α over ~3.5 m, while a path between them (g ≈ 23 at (5, 5)) or around them
// stays below α.
inline HazardField experimentOneHazard() {
  return HazardField({sourceWithPeakAt({3.5, 4.5}), sourceWithPeakAt({6.5, 5.5})});
}

// Variant: one source hidden exactly on the straight line.
inline HazardField hiddenSourceHazard() { return HazardField({sourceWithPeakAt({5.0, 5.0})}); }

// A GP that has seen the hazard noise-free on a grid of the given spacing over [lo, hi]².
inline std::shared_ptr<GaussianProcess> gpFromGrid(
    const HazardField& hazard, double lo, double hi, double spacing,
    GpHyperparameters h = experimentHyperparameters()) {
  auto gp = std::make_shared<GaussianProcess>(h);
  const int n = static_cast<int>(std::round((hi - lo) / spacing));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const Eigen::Vector2d p(lo + i * spacing, lo + j * spacing);
      gp->addSample(p, hazard.value(p));
    }
  }
  return gp;
}

// ∫ f ds along a polyline by the trapezoid rule on steps of at most `step` m, straight from
// RiskCost (independent of RiskLineIntegral).
inline double fineLineIntegral(const RiskCost& cost, const std::vector<Eigen::Vector2d>& path,
                               double step = 1e-3) {
  double total = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector2d a = path[k - 1];
    const Eigen::Vector2d b = path[k];
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    double previous = cost.evaluate(a, false).cost;
    for (int i = 1; i <= n; ++i) {
      const double f = cost.evaluate(a + (b - a) * (static_cast<double>(i) / n), false).cost;
      total += 0.5 * (previous + f) * length / n;
      previous = f;
    }
  }
  return total;
}

inline double polylineLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) length += (path[k] - path[k - 1]).norm();
  return length;
}

}  // namespace bitstar_test
}  // namespace riskplan
