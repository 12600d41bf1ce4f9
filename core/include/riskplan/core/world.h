#pragma once
// The known part of the environment: rectangular world bounds and the obstacle SDF.

#include <Eigen/Core>
#include <utility>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/signed_distance_field.h"

namespace riskplan {

struct WorldBounds {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();          // m
  Eigen::Vector2d max = Eigen::Vector2d::Constant(10.0);  // m
  bool contains(const Eigen::Vector2d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct World {
  WorldBounds bounds;
  OccupancyGrid occupancy;  // the truth the dense collision check uses
  SignedDistanceField sdf;  // built from occupancy; what the planners optimise against
};

// World whose bounds are the grid's extent and whose SDF is built from the grid.
inline World makeWorld(OccupancyGrid occupancy) {
  World world;
  world.bounds.min = occupancy.origin();
  world.bounds.max =
      occupancy.origin() +
      occupancy.resolution() * Eigen::Vector2d(occupancy.width(), occupancy.height());
  world.sdf = SignedDistanceField::fromOccupancy(occupancy);
  world.occupancy = std::move(occupancy);
  return world;
}

}  // namespace riskplan
