#include "riskplan/scenario/text_input.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "riskplan/scenario/scenario.h"

namespace riskplan {

namespace {

std::string fileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::size_t firstInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    int length = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte (RFC 3629 table)
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + length > n) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (int k = 2; k < length; ++k) {
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    }
    i += length;
  }
  return std::string::npos;
}

std::string readConfigText(const std::string& path, const std::string& what,
                           std::uintmax_t max_bytes) {
  auto fail = [&](int line, int column, const std::string& message) {
    throw ScenarioError({path, line, column}, "", message);
  };
  // stat, not open first: opening a FIFO blocks until a writer appears.
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) fail(0, 0, "cannot open " + what + ": no such file");
    fail(0, 0, "cannot open " + what + ": " + std::strerror(e));
  }
  if (!S_ISREG(info.st_mode)) {
    fail(0, 0, "is " + fileKind(info.st_mode) + ", not a " + what);
  }
  if (static_cast<std::uintmax_t>(info.st_size) > max_bytes) {
    fail(0, 0,
         what + " is " + std::to_string(info.st_size) + " bytes; at most " +
             std::to_string(max_bytes) + " are read");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(0, 0, "cannot open " + what + " for reading");
  std::string text;
  text.reserve(static_cast<std::size_t>(info.st_size));
  // Read at most one byte past the limit: the file may have grown since stat.
  char buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      fail(0, 0, what + " is larger than " + std::to_string(max_bytes) + " bytes");
    }
  }
  if (in.bad()) fail(0, 0, "cannot read " + what);

  const std::size_t bad = firstInvalidUtf8(text);
  if (bad != std::string::npos) {
    int line = 1, column = 1;
    for (std::size_t i = 0; i < bad; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
        ++column;  // count characters, not continuation bytes
      }
    }
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(text[bad]));
    fail(line, column,
         std::string("not valid UTF-8 (byte ") + hex + "); YAML files must be UTF-8 text");
  }
  if (text.find('\0') != std::string::npos) fail(0, 0, "contains a NUL byte; not a text file");
  return text;
}

namespace {

// Whether a line's content (comment removed, right-trimmed) ends with a block scalar header:
// '|' or '>' after a blank, ':' or '-' (or alone), then at most a chomping and an indent
// indicator in either order ("|", ">-", "|2+").
bool opensBlockScalar(const std::string& content) {
  std::size_t end = content.size();
  int indicators = 0;
  while (end > 0 && indicators < 2 &&
         (content[end - 1] == '+' || content[end - 1] == '-' ||
          std::isdigit(static_cast<unsigned char>(content[end - 1])))) {
    --end;
    ++indicators;
  }
  if (end == 0 || (content[end - 1] != '|' && content[end - 1] != '>')) return false;
  return end == 1 || std::strchr(" \t:-", content[end - 2]) != nullptr;
}

}  // namespace

void checkYamlShape(const std::string& path, const std::string& text) {
  auto fail = [&](int line, int column, const std::string& message) {
    throw ScenarioError({path, line, column}, "", message);
  };
  int depth = 0;               // open flow collections ([ and {)
  char quote = 0;              // the open quote character, 0 outside quotes
  int block_indent = -1;       // ≥ 0: inside a block scalar opened on a line of this indent
  bool closed_flow = false;    // the last non-blank character closed a top-level [ ] or { }
  int line_number = 0;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    begin = end + 1;
    ++line_number;
    std::size_t indent = 0;
    while (indent < line.size() && (line[indent] == ' ' || line[indent] == '\t')) ++indent;
    const bool blank = indent == line.size() || line[indent] == '#';
    // Block scalar text (after "key: |" or "key: >") is literal: blank lines and lines indented
    // deeper than the header's belong to it, and none of the checks below apply.
    if (block_indent >= 0 && quote == 0) {
      std::size_t spaces = 0;
      while (spaces < line.size() && line[spaces] == ' ') ++spaces;
      if (spaces == line.size() || static_cast<int>(spaces) > block_indent) {
        if (end == text.size()) break;
        continue;
      }
      block_indent = -1;
    }
    if (quote == 0 && indent > 0 && !blank &&
        line.find('\t') < indent) {
      fail(line_number, static_cast<int>(line.find('\t')) + 1,
           "YAML syntax error: a tab character in the indentation; YAML indents with spaces "
           "only");
    }
    // A ',' cannot start a plain scalar, so a line that starts with one outside a [ ] or { }
    // list is never valid YAML; yaml-cpp 0.7 loops forever, allocating, on several such inputs
    // ("- e[\n,", " -\n ,", found by fuzz_scenario and fuzz_campaign).
    if (quote == 0 && depth == 0 && indent < line.size() && line[indent] == ',') {
      fail(line_number, static_cast<int>(indent) + 1,
           "YAML syntax error: a line starts with ',' outside a [ ] or { } list");
    }
    if (quote == 0 && line.compare(0, 3, "---") == 0 &&
        (line.size() == 3 || line[3] == ' ' || line[3] == '\t')) {
      line.replace(0, 3, "   ");  // a document marker is not content
    }
    std::string content;  // the line outside comments, for the block scalar header test
    char previous = '\n';
    int column = 1;
    // Where a node can start: after the indentation, "- ", ": ", and inside [ ] or { } after
    // '[', '{' and ','. Only there does '[' or '{' open a flow collection and a quote open a
    // quoted scalar; elsewhere they are part of a plain scalar ("e[", "it's").
    bool node_start = quote == 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      const char next = i + 1 < line.size() ? line[i + 1] : ' ';
      const bool next_blank = next == ' ' || next == '\t';
      if (quote == 0 && c == '#' && std::strchr(" \t\n", previous) != nullptr) {
        break;  // the rest of the line is a comment
      }
      // Whether this character follows a closed top-level [ ] or { } with only blanks between.
      const bool after_closed_flow = closed_flow;
      if (c != ' ' && c != '\t') closed_flow = false;
      if (quote != 0) {
        if (quote == '"' && c == '\\') {
          ++i;  // skip the escaped character
          ++column;
        } else if (c == quote) {
          quote = 0;
        }
      } else if (c == ' ' || c == '\t') {
        // blanks keep the position's kind
      } else if ((c == '\'' || c == '"') && node_start) {
        quote = c;
        node_start = false;
      } else if ((c == '[' || c == '{') && node_start) {
        if (++depth > kMaxYamlNesting) {
          fail(line_number, column,
               "YAML nesting deeper than " + std::to_string(kMaxYamlNesting) + " levels");
        }
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
        node_start = false;
        closed_flow = depth == 0;
      } else if (c == ',' && depth == 0 && after_closed_flow) {
        // "[1]," or "{}," as a document: yaml-cpp 0.7 loops forever (found by fuzz_scenario).
        fail(line_number, column,
             "YAML syntax error: ',' after a closed [ ] or { } list, outside any list");
      } else if (c == ',' && depth > 0) {
        node_start = true;
      } else if (c == ':' && (next_blank || depth > 0)) {
        node_start = true;
      } else if ((c == '-' || c == '?') && node_start && next_blank) {
        // a sequence entry or a complex key: a node follows
      } else {
        node_start = false;
      }
      content += c;
      previous = c;
      if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++column;
    }
    while (!content.empty() && (content.back() == ' ' || content.back() == '\t')) content.pop_back();
    if (quote == 0 && depth == 0 && opensBlockScalar(content)) {
      block_indent = static_cast<int>(indent);
    }
    if (end == text.size()) break;
  }
}

}  // namespace riskplan
