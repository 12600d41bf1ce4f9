#pragma once
// Limits and helpers the scenario files' checks, the world builder and the map_server loader
// share (private to scenario/src).

#include <algorithm>
#include <cmath>
#include <string>

#include "riskplan/core/format.h"
#include "riskplan/core/world.h"

namespace riskplan::scenario_limits {

// Grids (the SDF grid, the figure grid) larger than this are refused rather than allocated.
constexpr double kMaxCellsPerSide = 20000.0;
constexpr double kMaxCells = 2.5e7;
// Relative slack so that an extent that is a whole number of cells (10 m / 0.05 m) is not
// rounded up to one more cell by floating-point noise.
constexpr double kCellCountSlack = 1e-6;

inline std::string formatBounds(const WorldBounds& b) {
  return "[" + formatNumber(b.min.x()) + ", " + formatNumber(b.max.x()) + "] x [" +
         formatNumber(b.min.y()) + ", " + formatNumber(b.max.y()) + "]";
}

// Cells needed to cover `extent` at `resolution`, as a double so huge counts cannot overflow.
inline double cellsToCover(double extent, double resolution) {
  return std::max(1.0, std::ceil(extent / resolution - kCellCountSlack));
}

}  // namespace riskplan::scenario_limits
