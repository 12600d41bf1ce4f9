#pragma once
// The readers of a scenario file's `risk:` and `planner:` sections, for the other files that
// set those keys (a campaign's variants): the same keys, types, names and defaults rules as a
// scenario file, because it is the same code. Includes yaml_reader.h (yaml-cpp types).

#include <string>
#include <vector>

#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/yaml_reader.h"

namespace riskplan {

// The keys of a scenario's `risk:` section.
const std::vector<std::string>& riskSectionKeys();

// Reads a `risk:` map at `path` onto *risk; only the keys in `allowed` may appear.
void readRiskSection(YamlReader* reader, const YAML::Node& node, const std::string& path,
                     ScenarioRisk* risk, const std::vector<std::string>& allowed = riskSectionKeys());

// Reads a `planner:` map at `path` onto *planner (type, igpmp2, bitstar). A `type` among
// `extra_types` is accepted and left to the caller (planner->type unchanged). Returns the type
// as written, or "" when the map has none. Does not touch bitstar.trigger_beta's default
// (kDefaultTriggerBetaFraction · β), which depends on the file's β: the caller sets it.
std::string readPlannerSection(YamlReader* reader, const YAML::Node& node, const std::string& path,
                               ScenarioPlanner* planner,
                               const std::vector<std::string>& extra_types = {});

}  // namespace riskplan
