#pragma once
// Reading a configuration file the user named (scenario, campaign, map YAML) before any
// parsing: the size is bounded (a 51 MB list would otherwise be parsed in full, in gigabytes,
// before the first "unknown key"), only regular files are read (a FIFO or /dev/zero would be
// read forever), and the text must be UTF-8 (YAML's encoding; a name that is not UTF-8 would
// only fail when run.json is written, after the whole episode).

#include <cstdint>
#include <string>

namespace riskplan {

// Scenario, campaign and map_server YAML files larger than this are refused unread.
constexpr std::uintmax_t kMaxConfigFileBytes = 1u << 20;  // 1 MiB

// The whole text of `path`, checked as above. Throws ScenarioError located at the file (or at
// the line and column of the first byte that is not UTF-8); `what` names the kind of file in
// messages ("scenario file").
std::string readConfigText(const std::string& path, const std::string& what,
                           std::uintmax_t max_bytes = kMaxConfigFileBytes);

// Flow collections ([ and {) nested deeper than this are refused before yaml-cpp sees them:
// it recurses once per level and reports only "bad file" when it gives up.
constexpr int kMaxYamlNesting = 64;

// Checks YAML text for what yaml-cpp reports misleadingly: a tab in the indentation (YAML
// indents with spaces only; yaml-cpp says "illegal map value") and flow nesting deeper than
// kMaxYamlNesting. Throws ScenarioError at the line and column.
void checkYamlShape(const std::string& path, const std::string& text);

// Offset of the first byte of `text` that does not belong to a well-formed UTF-8 sequence
// (overlong forms, surrogates and code points above U+10FFFF are ill-formed), or npos.
std::size_t firstInvalidUtf8(const std::string& text);

}  // namespace riskplan
