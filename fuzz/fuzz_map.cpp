// map_server loader: the first byte chooses what the rest is, the image (next to a fixed
// map YAML) or the map YAML (naming a fixed 4 x 4 PGM). Errors are std::runtime_error.

#include <fstream>
#include <stdexcept>

#include "fuzz_input.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/map_server_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string directory = riskplan_fuzz::workDirectory().string();
  static const bool fixed = [&] {
    std::ofstream(directory + "/fixed.pgm", std::ios::binary) << "P5\n4 4\n255\n"
                                                              << std::string(16, '\xff');
    std::ofstream(directory + "/fixed.yaml")
        << "image: image.bin\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
           "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    return true;
  }();
  (void)fixed;
  std::string yaml = directory + "/fixed.yaml";
  if (data[0] & 1) {
    yaml = riskplan_fuzz::writeInput("map.yaml", data + 1, size - 1);
  } else {
    riskplan_fuzz::writeInput("image.bin", data + 1, size - 1);
  }
  try {
    (void)riskplan::loadMapServerMap(yaml);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
