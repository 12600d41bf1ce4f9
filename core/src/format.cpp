#include "riskplan/core/format.h"

#include <algorithm>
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

std::string formatMeasure(double value) { return formatSignificant(value, 3); }

std::string formatSignificant(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
  return buffer;
}

std::string formatFixed(double value, int decimals) {
  char buffer[352];  // %.*f of 1e308 with a few decimals
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string formatPoint(const Eigen::Vector2d& p) {
  return "(" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ")";
}

std::string formatPoint(const Eigen::Vector2d& p, int decimals) {
  return "(" + formatFixed(p.x(), decimals) + ", " + formatFixed(p.y(), decimals) + ")";
}

namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

std::string closestName(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string* closest = nullptr;
  std::size_t best = 3;  // within two edits
  for (const std::string& candidate : candidates) {
    const std::size_t distance = editDistance(name, candidate);
    if (distance < best && distance < name.size()) {
      best = distance;
      closest = &candidate;
    }
  }
  return closest ? *closest : "";
}

}  // namespace riskplan
