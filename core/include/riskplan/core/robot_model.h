#pragma once
// Robot geometry: a configuration q (point: [x, y]; car: [x, y, θ]) carries body spheres
// (discs in 2-D) used by the obstacle factor and the dense collision check.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace riskplan {

enum class RobotType { kPoint, kCar };

// "point" or "car"; throws std::invalid_argument otherwise.
RobotType parseRobotType(const std::string& name);
std::string toString(RobotType type);

struct BodySphere {
  double radius = 0.2;                                // m
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // m, body frame (point robot: world frame)
};

class RobotModel {
 public:
  // Throws std::invalid_argument for no spheres or a non-positive radius.
  RobotModel(RobotType type, std::vector<BodySphere> spheres);

  RobotType type() const { return type_; }
  int configurationDim() const { return type_ == RobotType::kPoint ? 2 : 3; }  // d
  int stateDim() const { return 2 * configurationDim(); }                      // [q; q̇]
  const std::vector<BodySphere>& spheres() const { return spheres_; }
  double boundingRadius() const;  // max over spheres of |offset| + radius

  // World position of sphere k's centre for configuration q (length d):
  //   point: q + offset;  car: [x, y] + R(θ) offset.
  // If d_centre_d_q is non-null it receives the 2×d Jacobian (row-major, 2·d doubles).
  Eigen::Vector2d sphereCentre(const double* q, int k, double* d_centre_d_q = nullptr) const;

 private:
  RobotType type_;
  std::vector<BodySphere> spheres_;
};

}  // namespace riskplan
