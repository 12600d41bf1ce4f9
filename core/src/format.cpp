#include "riskplan/core/format.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace riskplan {

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

std::string formatMeasure(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

std::string formatPoint(const Eigen::Vector2d& p) {
  return "(" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ")";
}

}  // namespace riskplan
