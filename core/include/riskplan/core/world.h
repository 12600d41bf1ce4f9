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

// The world's bounds are obstacles to every planner: the SDF is that of the occupied cells
// together with the outside of the bounds (SignedDistanceField::withBoundaryWalls), and the
// dense collision check counts a body sphere that leaves the bounds as a collision, so the
// optimiser, BIT*'s validity check and the dense check agree on what is free.
struct World {
  WorldBounds bounds;
  OccupancyGrid occupancy;  // the truth the dense collision check uses
  SignedDistanceField sdf;  // occupancy ∪ outside-of-bounds; what the planners optimise against
};

// World with the given bounds whose SDF is built from the grid and the bounds' walls.
inline World makeWorld(OccupancyGrid occupancy, const WorldBounds& bounds) {
  World world;
  world.bounds = bounds;
  world.sdf = SignedDistanceField::fromOccupancy(occupancy).withBoundaryWalls(bounds.min,
                                                                              bounds.max);
  world.occupancy = std::move(occupancy);
  return world;
}

// World whose bounds are the grid's extent.
inline World makeWorld(OccupancyGrid occupancy) {
  WorldBounds bounds;
  bounds.min = occupancy.origin();
  bounds.max = occupancy.origin() +
               occupancy.resolution() * Eigen::Vector2d(occupancy.width(), occupancy.height());
  return makeWorld(std::move(occupancy), bounds);
}

}  // namespace riskplan
