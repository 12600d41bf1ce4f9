#pragma once
// Numbers and names in messages and files: one formatter for the whole library.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace riskplan {

// Shortest "%.Ng" (N ≥ 6) that reads back to the same double: "0.1", not "0.100000";
// "nan", "inf", "-inf" for non-finite values.
std::string formatNumber(double value);

// A measured quantity to three significant digits ("-0.05", not "-0.0500000000000001").
std::string formatMeasure(double value);

// "%.*g": `digits` significant digits (file columns of fixed precision, compact table cells).
std::string formatSignificant(double value, int digits);

// "%.*f": `decimals` digits after the point.
std::string formatFixed(double value, int decimals);

// "(x, y)" with formatNumber.
std::string formatPoint(const Eigen::Vector2d& p);
// "(x, y)" with formatFixed(·, decimals).
std::string formatPoint(const Eigen::Vector2d& p, int decimals);

// "a, b, c".
std::string joinNames(const std::vector<std::string>& names);

// Of `candidates`, the one nearest to `name` by edit distance (insertions, deletions,
// substitutions), if within two edits and fewer than name's length; "" otherwise. For the
// "did you mean" of unknown keys, subcommands and options.
std::string closestName(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace riskplan
