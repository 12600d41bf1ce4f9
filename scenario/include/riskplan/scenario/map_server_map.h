#pragma once
// ROS map_server maps (a YAML description and a PGM/PNG image) as occupancy grids: the
// scenario's `map.map_server` key and anyone holding such a map.

#include <string>

#include "riskplan/core/occupancy_grid.h"

namespace riskplan {

// Loads a ROS map_server map: YAML keys image, resolution, origin [x, y, yaw], negate,
// occupied_thresh, free_thresh (mode: trinary only). Occupancy p = (255 − v)/255 (or v/255 with
// negate); p > occupied_thresh is occupied; unknown (between thresholds) is treated as
// occupied (conservative). Throws std::runtime_error naming the file (and key) on bad input.
OccupancyGrid loadMapServerMap(const std::string& yaml_path);

}  // namespace riskplan
