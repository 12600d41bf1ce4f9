#pragma once
// The known part of the environment: rectangular world bounds and the obstacle SDF.

#include <Eigen/Core>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/signed_distance_field.h"

namespace riskplan {

struct WorldBounds {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();            // m
  Eigen::Vector2d max = Eigen::Vector2d::Constant(10.0);   // m
  bool contains(const Eigen::Vector2d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct World {
  WorldBounds bounds;
  OccupancyGrid occupancy;  // the truth the dense collision check uses
  SignedDistanceField sdf;  // built from occupancy; what the planners optimise against
};

}  // namespace riskplan
