#pragma once
// YAML reading shared by the loaders of user files (scenario, campaign, map_server map). It
// names yaml-cpp types, so including it needs yaml-cpp's headers (a private dependency of the
// library otherwise).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "riskplan/scenario/scenario.h"

namespace riskplan {

// The file position of a yaml-cpp mark (1-based; 0 when yaml-cpp gives none).
SourceLocation locationOf(const std::string& file, const YAML::Mark& mark);

// How a value reads in an error message: "an empty value", "'3'", "the string 'x'", "a list of
// 2 items", "a map".
std::string describe(const YAML::Node& node);

// Whether a scalar was written in quotes ("3" is a string, 3 a number).
bool isQuoted(const YAML::Node& node);

// Key paths in messages: "risk" + "beta" → "risk.beta", "map.circles" + 2 → "map.circles[2]".
std::string childPath(const std::string& parent, const std::string& key);
std::string elementPath(const std::string& parent, std::size_t index);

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

}  // namespace riskplan
