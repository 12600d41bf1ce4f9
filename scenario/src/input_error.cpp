#include "riskplan/scenario/input_error.h"

#include <algorithm>
#include <sstream>
#include <utility>

namespace riskplan {
namespace {

std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

}  // namespace

std::string formatInputError(const SourceLocation& where, const std::string& key_path,
                             const std::string& message) {
  std::ostringstream os;
  os << where.file;
  if (where.line > 0) os << ':' << where.line << ':' << where.column;
  if (!where.file.empty() || where.line > 0) os << ": ";
  if (!key_path.empty()) os << key_path << ": ";
  os << message;
  return oneLine(os.str());
}

ScenarioError::ScenarioError(SourceLocation location, std::string key_path, std::string message)
    : std::runtime_error(formatInputError(location, key_path, message)),
      location_(std::move(location)),
      key_path_(std::move(key_path)),
      message_(oneLine(std::move(message))) {}

std::string childPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string elementPath(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

SourceLocation locateKey(const std::string& file,
                         const std::map<std::string, SourceLocation>& locations,
                         const std::string& key_path) {
  std::string path = key_path;
  while (true) {
    const auto it = locations.find(path);
    if (it != locations.end()) return it->second;
    if (path.empty()) return {file, 0, 0};
    const std::size_t cut = path.find_last_of(".[");
    path = cut == std::string::npos ? "" : path.substr(0, cut);
  }
}

}  // namespace riskplan
