#pragma once
// Wall-clock seconds since a steady_clock time point: the planners' planning_time_s.

#include <chrono>

namespace riskplan {

inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace riskplan
