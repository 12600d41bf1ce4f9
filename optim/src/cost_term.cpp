#include "riskplan/optim/cost_term.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "riskplan/factors/interpolated_cost.h"

namespace riskplan {
namespace {

std::string range(int lo, int hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

void requireIndex(const char* who, int i, int lo, int hi, const char* what) {
  if (i < lo || i > hi) {
    throw std::invalid_argument(std::string("CostTermContext::") + who +
                                ": i = " + std::to_string(i) + " outside " + range(lo, hi) + " (" +
                                what + ")");
  }
}

void requireCost(const char* who, const std::unique_ptr<ceres::CostFunction>& cost) {
  if (cost == nullptr) {
    throw std::invalid_argument(std::string("CostTermContext::") + who + ": cost is null");
  }
  if (cost->num_residuals() < 1) {
    throw std::invalid_argument(std::string("CostTermContext::") + who + ": cost has " +
                                std::to_string(cost->num_residuals()) + " residuals");
  }
}

std::string blockSizes(const ceres::CostFunction& cost) {
  std::string s;
  for (int size : cost.parameter_block_sizes()) s += (s.empty() ? "" : ", ") + std::to_string(size);
  return "[" + s + "]";
}

}  // namespace

CostTermContext::CostTermContext(const Trajectory& trajectory, int first_free,
                                 std::vector<double> interpolation_times)
    : trajectory_(trajectory),
      first_free_(first_free),
      interpolation_times_(std::move(interpolation_times)) {
  if (first_free < 1 || first_free >= trajectory.numIntervals()) {
    throw std::invalid_argument(
        "CostTermContext: first_free = " + std::to_string(first_free) +
        " outside [1, N − 1] with N = " + std::to_string(trajectory.numIntervals()));
  }
}

Trajectory::ConstSegment CostTermContext::state(int i) const {
  if (i < heldIndex() || i > numIntervals()) {
    throw std::out_of_range("CostTermContext::state: i = " + std::to_string(i) +
                            " is not in the window " + range(heldIndex(), numIntervals()));
  }
  return trajectory_.x(i);
}

void CostTermContext::addStateCost(int i, std::unique_ptr<ceres::CostFunction> cost,
                                   std::unique_ptr<ceres::LossFunction> loss) {
  requireIndex("addStateCost", i, firstFree(), lastFree(), "free support states");
  requireCost("addStateCost", cost);
  const std::vector<int>& sizes = cost->parameter_block_sizes();
  if (sizes.size() == 1 && sizes[0] == configurationDim()) {
    cost = std::make_unique<ConfigurationCost>(std::move(cost), configurationDim());
  } else if (sizes.size() != 1 || sizes[0] != stateDim()) {
    throw std::invalid_argument("CostTermContext::addStateCost: cost has parameter blocks " +
                                blockSizes(*cost) + ", expected [" + std::to_string(stateDim()) +
                                "] (x) or [" + std::to_string(configurationDim()) + "] (q)");
  }
  addBlock(std::move(cost), std::move(loss), i, -1);
  ++num_added_;
}

void CostTermContext::addIntervalCost(int i, std::unique_ptr<ceres::CostFunction> cost,
                                      std::unique_ptr<ceres::LossFunction> loss) {
  requireIndex("addIntervalCost", i, heldIndex(), lastFree(), "interval starts in the window");
  requireCost("addIntervalCost", cost);
  const std::vector<int>& sizes = cost->parameter_block_sizes();
  if (sizes.size() != 2 || sizes[0] != stateDim() || sizes[1] != stateDim()) {
    throw std::invalid_argument("CostTermContext::addIntervalCost: cost has parameter blocks " +
                                blockSizes(*cost) + ", expected [" + std::to_string(stateDim()) +
                                ", " + std::to_string(stateDim()) + "]");
  }
  addBlock(std::move(cost), std::move(loss), i, i + 1);
  ++num_added_;
}

void CostTermContext::addInterpolatedCost(int i, double tau_s,
                                          std::unique_ptr<ceres::CostFunction> cost,
                                          std::unique_ptr<ceres::LossFunction> loss) {
  requireIndex("addInterpolatedCost", i, heldIndex(), lastFree(), "interval starts in the window");
  requireCost("addInterpolatedCost", cost);
  // InterpolatedCost checks the inner shape and 0 ≤ τ ≤ Δ.
  auto lifted =
      std::make_unique<InterpolatedCost>(std::move(cost), configurationDim(), dt(), tau_s);
  addBlock(std::move(lifted), std::move(loss), i, i + 1);
  ++num_added_;
}

void PointwiseCostTerm::addResiduals(CostTermContext& context) const {
  if (at_interpolated_points_) {
    for (int i = context.heldIndex(); i <= context.lastFree(); ++i) {
      for (double tau : context.interpolationTimes()) {
        const CostPoint point{i, tau, context.time(i) + tau, false, context.configurationDim()};
        std::unique_ptr<ceres::CostFunction> cost = makeCost(point);
        if (cost != nullptr) context.addInterpolatedCost(i, tau, std::move(cost), makeLoss(point));
      }
    }
  }
  if (at_support_states_) {
    for (int i = context.firstFree(); i <= context.lastFree(); ++i) {
      const CostPoint point{i, 0.0, context.time(i), true, context.configurationDim()};
      std::unique_ptr<ceres::CostFunction> cost = makeCost(point);
      if (cost != nullptr) context.addStateCost(i, std::move(cost), makeLoss(point));
    }
  }
}

}  // namespace riskplan
