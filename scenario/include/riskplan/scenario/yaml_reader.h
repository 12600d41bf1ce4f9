#pragma once
// The one strict YAML reader of every loader of user files (scenario, campaign, map_server
// map). It names yaml-cpp types, so including it needs yaml-cpp's headers (a private
// dependency of the library otherwise); only the loaders' .cpp files include it.
//
// Strict means: unknown and duplicate keys are errors (yaml-cpp keeps duplicates, lookups
// return the first); a quoted scalar ('1.5', !!str 5) is a string, never a number or boolean
// (YAML says so, and accepting it would hide a type error); numbers are finite and integers in
// range. yaml-cpp 0.7 gives no mark for an absent key, so a missing key is reported at the line
// of its parent.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "riskplan/core/format.h"
#include "riskplan/scenario/input_error.h"

namespace riskplan {

// The file position of a yaml-cpp mark (1-based; 0 when yaml-cpp gives none).
SourceLocation locationOf(const std::string& file, const YAML::Mark& mark);

// How a value reads in an error message: "an empty value", "'3'", "the string 'x'", "a list of
// 2 items", "a map".
std::string describe(const YAML::Node& node);

// Whether a scalar was written in quotes ("3" is a string, 3 a number).
bool isQuoted(const YAML::Node& node);

// A scalar as the loaders read it: strictly typed — a quoted "3" is a string, not a number —
// numbers finite, integers within their type. Each returns "" and sets *out, or returns the
// message for the key ("expected a number, got the string '3'") and leaves *out alone.
std::string scalarValue(const YAML::Node& node, double* out);
std::string scalarValue(const YAML::Node& node, int* out);
std::string scalarValue(const YAML::Node& node, std::uint64_t* out);
std::string scalarValue(const YAML::Node& node, bool* out);
std::string scalarValue(const YAML::Node& node, std::string* out);

// The one document of `text`, read from `path`. Throws ScenarioError at the line and column
// for a YAML syntax error, for an empty file ("the file is empty: a <kind> needs <needs>") and
// for a second document.
//
// It never calls YAML::LoadAll: on a token the parser does not consume (a top-level list, then
// a quoted line and a comma: "- a\n\"x\",\n"), yaml-cpp 0.7 reports an empty document at that
// token again and again, so LoadAll loops forever, allocating. Here at most two documents are
// read and a second one is an error. (The first document is parsed twice, once into the node
// and once by the event parser: yaml-cpp offers no public way to build a node from events.)
YAML::Node loadOneYamlDocument(const std::string& path, const std::string& text,
                               const std::string& kind, const std::string& needs);

class YamlSection;

// Reads one file and records where every key path was written into the caller's map (key path
// → location), so that value checks run later on the parsed struct can still name the line.
// Every error is a ScenarioError "file:line:col: key.path: message".
class YamlReader {
 public:
  YamlReader(std::string file, std::map<std::string, SourceLocation>* locations)
      : file_(std::move(file)), locations_(*locations) {}

  const std::string& file() const { return file_; }
  SourceLocation locate(const std::string& key_path) const {
    return locateKey(file_, locations_, key_path);
  }

  // An error about key_path, at where at_path (or its nearest written ancestor) was written.
  [[noreturn]] void fail(const std::string& at_path, const std::string& key_path,
                         const std::string& message) const {
    throw ScenarioError(locate(at_path), key_path, message);
  }
  [[noreturn]] void fail(const std::string& key_path, const std::string& message) const {
    fail(key_path, key_path, message);
  }
  // An error at a node's own position.
  [[noreturn]] void failAt(const YAML::Node& node, const std::string& key_path,
                           const std::string& message) const {
    throw ScenarioError(locationOf(file_, node.Mark()), key_path, message);
  }

  void record(const std::string& path, const YAML::Node& node) {
    locations_[path] = locationOf(file_, node.Mark());
  }

  // A map whose keys are checked against `allowed` and recorded (defined below). `renamed`:
  // keys of older files → the message that names the new key.
  YamlSection section(const YAML::Node& node, const std::string& path,
                      const std::vector<std::string>& allowed,
                      const std::map<std::string, std::string>& renamed = {});

  // The items of a list, each recorded at path[i].
  std::vector<YAML::Node> list(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence()) fail(path, "expected a list, got " + describe(node));
    std::vector<YAML::Node> items;
    for (std::size_t i = 0; i < node.size(); ++i) {
      record(elementPath(path, i), node[i]);
      items.push_back(node[i]);
    }
    return items;
  }

  // A scalar of the key's type (scalarValue), or the key's error.
  template <typename T>
  void parse(const YAML::Node& node, const std::string& path, T* out) const {
    const std::string error = scalarValue(node, out);
    if (!error.empty()) fail(path, error);
  }
  // [x, y]: a list of exactly two numbers.
  void parse(const YAML::Node& node, const std::string& path, Eigen::Vector2d* out) {
    if (!node.IsSequence() || node.size() != 2) {
      fail(path, "expected [x, y] (a list of 2 numbers), got " + describe(node));
    }
    const std::vector<YAML::Node> items = list(node, path);
    for (int i = 0; i < 2; ++i) parse(items[i], elementPath(path, i), &(*out)[i]);
  }

  // A string from a closed set of names.
  template <typename E>
  E choice(const YAML::Node& node, const std::string& path,
           const std::vector<std::pair<std::string, E>>& options) const {
    std::string text;
    parse(node, path, &text);
    std::vector<std::string> names;
    for (const auto& [name, value] : options) {
      if (text == name) return value;
      names.push_back(name);
    }
    fail(path, "must be one of " + joinNames(names) + ", got '" + text + "'");
  }

  // A string turned into a value by a library parse function that throws
  // std::invalid_argument with its own explanation.
  template <typename ParseFunction>
  auto parseName(const YAML::Node& node, const std::string& path,
                 ParseFunction parse_name) const {
    std::string text;
    parse(node, path, &text);
    try {
      return parse_name(text);
    } catch (const std::invalid_argument& e) {
      fail(path, e.what());
    }
  }

 private:
  std::string file_;
  std::map<std::string, SourceLocation>& locations_;
};

// A YAML map whose keys were checked against the allowed list; lookups by key name.
class YamlSection {
 public:
  // Throws for a value that is not a map, a key that is not a plain name, a renamed key (its
  // message), an unknown key (with the closest allowed one, "did you mean") and a duplicate key.
  YamlSection(YamlReader* reader, const YAML::Node& node, std::string path,
              const std::vector<std::string>& allowed,
              const std::map<std::string, std::string>& renamed = {});

  bool has(const std::string& key) const { return values_.count(key) > 0; }
  // The keys written, in file order.
  const std::vector<std::string>& keys() const { return written_; }
  const std::string& path() const { return path_; }
  std::string path(const std::string& key) const { return childPath(path_, key); }
  YAML::Node get(const std::string& key) const {
    const auto it = values_.find(key);
    return it == values_.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  }
  // The value of a key that must be present; a missing key is reported at this section.
  YAML::Node require(const std::string& key, const std::string& why = "") const {
    if (!has(key)) {
      reader_->fail(path_, path(key),
                    "missing required key" + (why.empty() ? "" : " (" + why + ")"));
    }
    return get(key);
  }

  // Parses key into *out when present; returns whether it was.
  template <typename T>
  bool read(const std::string& key, T* out) const {
    if (!has(key)) return false;
    reader_->parse(get(key), path(key), out);
    return true;
  }
  template <typename T>
  bool read(const std::string& key, std::optional<T>* out) const {
    T value{};
    if (!read(key, &value)) return false;
    *out = value;
    return true;
  }
  // Parses a key that must be present.
  template <typename T>
  void readRequired(const std::string& key, T* out) const {
    reader_->parse(require(key), path(key), out);
  }

 private:
  YamlReader* reader_;
  std::string path_;
  std::map<std::string, YAML::Node> values_;
  std::vector<std::string> written_;
};

inline YamlSection YamlReader::section(const YAML::Node& node, const std::string& path,
                                       const std::vector<std::string>& allowed,
                                       const std::map<std::string, std::string>& renamed) {
  return YamlSection(this, node, path, allowed, renamed);
}

}  // namespace riskplan
