#pragma once
// Errors in files the user wrote (scenario, campaign, map_server map): one line each,
// `file:line:col: key.path: message`, so an editor can jump to it and a user can read it.

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>

namespace riskplan {

// A place in a user file; line and column are 1-based, 0 when unknown (a scenario built in
// code, or a value that was defaulted).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

// The one-line form of every input error and warning: "file:line:col: key.path: message" (the
// location part shrinks to "file: " when the line is unknown, the key part disappears for
// document-level errors; line breaks in the message become spaces).
std::string formatInputError(const SourceLocation& where, const std::string& key_path,
                             const std::string& message);

// what() is formatInputError(location, key_path, message).
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(SourceLocation location, std::string key_path, std::string message);

  const SourceLocation& location() const { return location_; }
  const std::string& keyPath() const { return key_path_; }
  const std::string& message() const { return message_; }  // without location and key

 private:
  SourceLocation location_;
  std::string key_path_;
  std::string message_;
};

// Key paths in messages: "risk" + "beta" → "risk.beta", "map.circles" + 2 → "map.circles[2]".
std::string childPath(const std::string& parent, const std::string& key);
std::string elementPath(const std::string& parent, std::size_t index);

// Where key_path ("risk.beta", "map.circles[2].radius") or, failing that, its nearest written
// ancestor was written, by the key path → location record a loader kept; {file, 0, 0} when
// none was.
SourceLocation locateKey(const std::string& file,
                         const std::map<std::string, SourceLocation>& locations,
                         const std::string& key_path);

}  // namespace riskplan
