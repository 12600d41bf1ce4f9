#pragma once
// File and CSV helpers shared by the campaign tests (whole runs, shards and merges).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace riskplan {
namespace test_csv {

inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// One CSV line's fields; a comma inside double quotes does not split (the quotes are kept).
inline std::vector<std::string> splitComma(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

}  // namespace test_csv
}  // namespace riskplan
