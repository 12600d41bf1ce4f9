#include "riskplan/core/robot_model.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace riskplan {

RobotType parseRobotType(const std::string& name) {
  if (name == "point") return RobotType::kPoint;
  if (name == "car") return RobotType::kCar;
  throw std::invalid_argument("unknown robot type '" + name + "' (expected 'point' or 'car')");
}

std::string toString(RobotType type) {
  switch (type) {
    case RobotType::kPoint:
      return "point";
    case RobotType::kCar:
      return "car";
  }
  return "unknown";
}

RobotModel::RobotModel(RobotType type, std::vector<BodySphere> spheres)
    : type_(type), spheres_(std::move(spheres)) {
  if (type_ != RobotType::kPoint && type_ != RobotType::kCar) {
    throw std::invalid_argument("RobotModel: invalid robot type");
  }
  if (spheres_.empty()) {
    throw std::invalid_argument("RobotModel: at least one body sphere is required");
  }
  for (std::size_t k = 0; k < spheres_.size(); ++k) {
    const BodySphere& s = spheres_[k];
    if (!(s.radius > 0.0) || !std::isfinite(s.radius)) {
      throw std::invalid_argument("RobotModel: sphere " + std::to_string(k) +
                                  " radius must be positive and finite, got " +
                                  formatNumber(s.radius));
    }
    if (!s.offset.allFinite()) {
      throw std::invalid_argument("RobotModel: sphere " + std::to_string(k) +
                                  " offset must be finite");
    }
  }
}

double RobotModel::boundingRadius() const {
  double r = 0.0;
  for (const BodySphere& s : spheres_) r = std::max(r, s.offset.norm() + s.radius);
  return r;
}

// point: p = q + o,            ∂p/∂q = I₂.
// car:   p = [x, y] + R(θ) o,  ∂p/∂[x, y] = I₂,  ∂p/∂θ = R'(θ) o = [−s oₓ − c o_y; c oₓ − s o_y].
Eigen::Vector2d RobotModel::sphereCentre(const double* q, int k, double* d_centre_d_q) const {
  if (k < 0 || k >= static_cast<int>(spheres_.size())) {
    throw std::out_of_range("RobotModel::sphereCentre: sphere index " + std::to_string(k) +
                            " out of range [0, " + std::to_string(spheres_.size()) + ")");
  }
  const Eigen::Vector2d& o = spheres_[k].offset;
  if (type_ == RobotType::kPoint) {
    if (d_centre_d_q != nullptr) {
      d_centre_d_q[0] = 1.0;
      d_centre_d_q[1] = 0.0;
      d_centre_d_q[2] = 0.0;
      d_centre_d_q[3] = 1.0;
    }
    return Eigen::Vector2d(q[0] + o.x(), q[1] + o.y());
  }
  const double c = std::cos(q[2]);
  const double s = std::sin(q[2]);
  if (d_centre_d_q != nullptr) {
    // Row-major 2×3.
    d_centre_d_q[0] = 1.0;
    d_centre_d_q[1] = 0.0;
    d_centre_d_q[2] = -s * o.x() - c * o.y();
    d_centre_d_q[3] = 0.0;
    d_centre_d_q[4] = 1.0;
    d_centre_d_q[5] = c * o.x() - s * o.y();
  }
  return Eigen::Vector2d(q[0] + c * o.x() - s * o.y(), q[1] + s * o.x() + c * o.y());
}

}  // namespace riskplan
