#include "riskplan/core/text_input.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "riskplan/core/scenario.h"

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

void checkYamlShape(const std::string& path, const std::string& text) {
  auto fail = [&](int line, int column, const std::string& message) {
    throw ScenarioError({path, line, column}, "", message);
  };
  int line = 1, column = 1, depth = 0;
  bool line_start = true;  // only spaces and tabs so far on this line
  char quote = 0;          // the open quote character, 0 outside quotes
  bool comment = false;
  bool seen_content = false;  // anything but blanks, comments and "---" so far
  char previous = '\n';
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      column = 1;
      line_start = true;
      comment = false;
      previous = c;
      continue;
    }
    if (line_start && c == '\t' && quote == 0) {
      // Only when the line holds something: a tab on a blank line is harmless.
      std::size_t k = i;
      while (k < text.size() && (text[k] == ' ' || text[k] == '\t')) ++k;
      if (k < text.size() && text[k] != '\n' && text[k] != '\r' && text[k] != '#') {
        fail(line, column,
             "YAML syntax error: a tab character in the indentation; YAML indents with spaces "
             "only");
      }
    }
    // A ',' opening a line at depth 0 is never valid YAML (',' cannot start a plain scalar),
    // and yaml-cpp 0.7 loops forever, allocating, on one that opens a document (found by
    // fuzz_scenario).
    // Indented, it can be block scalar text, unless nothing but comments came before.
    if (c == ',' && line_start && depth == 0 && quote == 0 && !comment &&
        (column == 1 || !seen_content)) {
      fail(line, column, "YAML syntax error: a line starts with ',' outside a [ ] or { } list");
    }
    if (line_start && column == 1 && quote == 0 && text.compare(i, 3, "---") == 0) {
      i += 2;  // a document marker is not content
      column += 3;
      previous = ' ';  // what follows the marker is read as the start of a line
      continue;
    }
    if (c != ' ' && c != '\t' && c != '\r' && c != '#' && !comment && quote == 0) {
      seen_content = true;
    }
    if (c != ' ' && c != '\t') line_start = false;
    if (!comment) {
      if (quote != 0) {
        if (quote == '"' && c == '\\') {
          ++i;  // skip the escaped character (a newline escape is rare enough to ignore)
          ++column;
        } else if (c == quote) {
          quote = 0;
        }
      } else if (c == '#' && (previous == ' ' || previous == '\t' || previous == '\n')) {
        comment = true;
      } else if ((c == '\'' || c == '"') && std::strchr(" \t\n[{,:-", previous) != nullptr) {
        quote = c;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxYamlNesting) {
          fail(line, column,
               "YAML nesting deeper than " + std::to_string(kMaxYamlNesting) + " levels");
        }
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
      }
    }
    previous = c;
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++column;
  }
}

}  // namespace riskplan
