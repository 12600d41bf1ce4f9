#pragma once
// The loaders read files by path, so each fuzz input is written to a file in a directory of
// this process's own (created once, reused for every input).

#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace riskplan_fuzz {

inline const std::filesystem::path& workDirectory() {
  static const std::filesystem::path directory = [] {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "riskplan_fuzz_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) abort();
    return std::filesystem::path(pattern);
  }();
  return directory;
}

inline std::string writeInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = workDirectory() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.string();
}

}  // namespace riskplan_fuzz
