#include "riskplan/scenario/yaml_reader.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace riskplan {

namespace {

// Remembers where the last document started; builds nothing.
class DocumentStart : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { mark_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  const YAML::Mark& mark() const { return mark_; }

 private:
  YAML::Mark mark_ = YAML::Mark::null_mark();
};

// Whether line `line` (0-based) of `text` starts with the document marker "---".
bool startsWithDocumentMarker(const std::string& text, int line) {
  std::size_t begin = 0;
  for (int i = 0; i < line && begin != std::string::npos; ++i) {
    begin = text.find('\n', begin);
    if (begin != std::string::npos) ++begin;
  }
  return begin != std::string::npos && text.compare(begin, 3, "---") == 0;
}

}  // namespace

SourceLocation locationOf(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return {file, 0, 0};
  return {file, mark.line + 1, mark.column + 1};
}

bool isQuoted(const YAML::Node& node) {
  return node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str";
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      return (isQuoted(node) ? "the string '" : "'") + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + " item" + (node.size() == 1 ? "" : "s");
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Undefined:
      break;
  }
  return "an undefined value";
}

std::string scalarValue(const YAML::Node& node, double* out) {
  double value = 0.0;
  if (!node.IsScalar() || isQuoted(node) || !YAML::convert<double>::decode(node, value)) {
    return "expected a number, got " + describe(node);
  }
  if (!std::isfinite(value)) return "must be a finite number, got " + node.Scalar();
  *out = value;
  return "";
}

std::string scalarValue(const YAML::Node& node, int* out) {
  long long value = 0;
  if (!node.IsScalar() || isQuoted(node) || !YAML::convert<long long>::decode(node, value)) {
    return "expected an integer, got " + describe(node);
  }
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    return "integer out of range, got " + node.Scalar();
  }
  *out = static_cast<int>(value);
  return "";
}

std::string scalarValue(const YAML::Node& node, std::uint64_t* out) {
  unsigned long long value = 0;
  if (!node.IsScalar() || isQuoted(node) ||
      !YAML::convert<unsigned long long>::decode(node, value)) {
    return "expected an integer in [0, 2^64 - 1], got " + describe(node);
  }
  *out = static_cast<std::uint64_t>(value);
  return "";
}

std::string scalarValue(const YAML::Node& node, bool* out) {
  bool value = false;
  if (!node.IsScalar() || isQuoted(node) || !YAML::convert<bool>::decode(node, value)) {
    return "expected true or false, got " + describe(node);
  }
  *out = value;
  return "";
}

std::string scalarValue(const YAML::Node& node, std::string* out) {
  if (!node.IsScalar()) return "expected a string, got " + describe(node);
  *out = node.Scalar();
  return "";
}

YamlSection::YamlSection(YamlReader* reader, const YAML::Node& node, std::string path,
                         const std::vector<std::string>& allowed,
                         const std::map<std::string, std::string>& renamed)
    : reader_(reader), path_(std::move(path)) {
  if (!node.IsMap()) {
    reader_->fail(path_,
                  "expected a map with keys " + joinNames(allowed) + ", got " + describe(node));
  }
  for (const auto& entry : node) {
    // Copies: the iterator yields a temporary pair, so references into it would dangle.
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) {
      reader_->failAt(key, path_, "keys must be plain names, got " + describe(key));
    }
    const std::string name = key.Scalar();
    const std::string key_path = childPath(path_, name);
    if (const auto old = renamed.find(name); old != renamed.end()) {
      reader_->failAt(key, key_path, old->second);
    }
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string message = "unknown key";
      const std::string closest = closestName(name, allowed);
      if (!closest.empty()) message += " (did you mean '" + closest + "'?)";
      reader_->failAt(key, key_path, message + "; allowed keys: " + joinNames(allowed));
    }
    if (has(name)) {
      reader_->failAt(key, key_path,
                      "duplicate key (first written at line " +
                          std::to_string(reader_->locate(key_path).line) + ")");
    }
    reader_->record(key_path, key);
    values_[name] = entry.second;
    written_.push_back(name);
  }
}

YAML::Node loadOneYamlDocument(const std::string& path, const std::string& text,
                               const std::string& kind, const std::string& needs) {
  auto fail = [&](const SourceLocation& where, const std::string& message) {
    throw ScenarioError(where, "", message);
  };
  YAML::Node root;
  bool second_document = false;
  DocumentStart start;
  try {
    root = YAML::Load(text);
    // Count documents with the event parser, stopping at the second (see the header).
    std::istringstream in(text);
    YAML::Parser parser(in);
    const bool first_document = parser.HandleNextDocument(start);
    second_document = first_document && parser.HandleNextDocument(start);
  } catch (const YAML::Exception& e) {
    fail(locationOf(path, e.mark), "YAML syntax error: " + e.msg);
  }
  if (second_document) {
    const SourceLocation where = locationOf(path, start.mark());
    if (start.mark().is_null() || startsWithDocumentMarker(text, start.mark().line)) {
      fail(where, "a " + kind + " holds one YAML document; a second one starts here");
    }
    fail(where,
         "YAML syntax error: this does not continue the document above (yaml-cpp reads it as "
         "the start of a second document)");
  }
  if (root.IsNull()) {
    fail({path, 1, 1}, "the file is empty: a " + kind + " needs " + needs);
  }
  return root;
}

}  // namespace riskplan
