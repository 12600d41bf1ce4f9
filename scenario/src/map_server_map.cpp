// ROS map_server map loader (YAML description + PGM/PNG image).
//
// Conventions and decisions:
// - `image` is resolved relative to the YAML file's directory unless absolute.
// - `origin` is [x, y, yaw], the world pose of the image's lower-left pixel; only yaw = 0 is
//   supported (a rotated map would need a rotated grid, which OccupancyGrid is not), and any
//   other yaw is an error rather than being silently ignored.
// - Pixel value v ∈ [0, 255] (colour images are reduced to grey by stb's luminance weights)
//   gives occupancy probability p = (255 − v)/255, or p = v/255 with negate: 1.
//   p > occupied_thresh → occupied; p < free_thresh → free; otherwise unknown, and unknown is
//   treated as occupied: a planner must not route through space nobody has seen.
// - `mode` is optional; "trinary" (the default) and "scale" give the same boolean grid, since
//   scale only differs in the values it assigns between the thresholds, which are unknown
//   (hence occupied) here. "raw" is rejected.
// - Image row 0 is the top of the map, i.e. grid row iy = height − 1.
// - Read by yaml_reader.h like every user file: unknown and duplicate keys, quoted numbers
//   and non-finite values are errors.
// - Decoded formats: PNG and binary PNM (P5 PGM, P6 PPM), the formats map_saver writes.
//
// - The image header is checked before anything is decoded: the dimensions against the grid
//   limits that worlds built from primitives get (a 948 KB PNG can hold 30000² pixels), and a
//   PGM/PPM's pixel data against the file length (stb_image does not notice short PNM data;
//   the missing pixels would keep whatever memory held). PNG data is checked by stb's zlib.
//
// Every error is a ScenarioError "path:line:col: key: message" (a missing key at the line of
// the top-level mapping).

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "riskplan/core/format.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/scenario/yaml_reader.h"
#include "scenario_limits.h"
#include "riskplan/scenario/text_input.h"

// stb_image is implemented here and only here; STB_IMAGE_STATIC keeps its symbols private to
// this translation unit so no other library's copy can clash with it.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_PNM
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace riskplan {
namespace {

namespace fs = std::filesystem;

struct StbiDeleter {
  void operator()(unsigned char* pixels) const { stbi_image_free(pixels); }
};

// The same limits as a grid rasterised from primitives.
constexpr auto kMaxPixelsPerSide = static_cast<std::int64_t>(scenario_limits::kMaxCellsPerSide);
constexpr auto kMaxPixels = static_cast<std::int64_t>(scenario_limits::kMaxCells);
// Bytes read of an image file at most; a 20000 × 1250 16-bit RGB PPM is 150 MB.
constexpr std::uintmax_t kMaxImageBytes = 256u << 20;
// Deflate cannot compress better than about 1032:1, so a PNG shorter than its raw pixel rows
// over this cannot hold them.
constexpr double kMaxDeflateRatio = 1100.0;

// What the header of an image says, read without decoding it.
struct ImageHeader {
  std::int64_t width = 0;
  std::int64_t height = 0;
  double raw_bytes = 0.0;  // decoded pixel data: PNM exactly, PNG with row filter bytes
  bool png = false;
};

// Returns an error message, or empty; fills *header.
std::string readImageHeader(const std::string& bytes, ImageHeader* header) {
  static const char kPngMagic[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
    // Signature, then the IHDR chunk: length (13), "IHDR", width, height (big-endian), bit
    // depth, colour type.
    if (bytes.size() < 33 || bytes.compare(12, 4, "IHDR") != 0) {
      return "truncated PNG: no IHDR header";
    }
    auto be32 = [&](std::size_t at) {
      std::int64_t v = 0;
      for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
      return v;
    };
    header->png = true;
    header->width = be32(16);
    header->height = be32(20);
    const int depth = static_cast<unsigned char>(bytes[24]);
    const int colour = static_cast<unsigned char>(bytes[25]);
    const int channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
    // In double: IHDR holds up to 2^32 − 1 per side (found by fuzz_map as an overflow).
    const double row_bits = static_cast<double>(header->width) * channels * std::max(depth, 1);
    header->raw_bytes = static_cast<double>(header->height) * (1.0 + std::ceil(row_bits / 8.0));
    // A header past the size limits is reported by the caller as that, before the chunks.
    if (header->width > kMaxPixelsPerSide || header->height > kMaxPixelsPerSide ||
        header->width * header->height > kMaxPixels) {
      return {};
    }
    // Walk the chunks (length, type, data, CRC) up to IEND: every chunk must lie inside the
    // file, and an IDAT chunk must not be empty — the system stb_image copies a zero-length
    // IDAT through a null buffer (undefined behaviour, found by fuzz_map).
    for (std::size_t at = 8; at + 8 <= bytes.size();) {
      const std::int64_t length = be32(at);
      const std::string type = bytes.substr(at + 4, 4);
      if (static_cast<double>(at) + 12.0 + static_cast<double>(length) >
          static_cast<double>(bytes.size())) {
        const bool printable = std::all_of(type.begin(), type.end(), [](char c) {
          return std::isalpha(static_cast<unsigned char>(c)) != 0;
        });
        return "truncated PNG: " + (printable ? "chunk '" + type + "'" : std::string("a chunk")) +
               " at byte " + std::to_string(at) + " runs past the end of the file";
      }
      if (type == "IDAT" && length == 0) return "corrupt PNG: an empty IDAT chunk";
      if (type == "IEND") break;
      at += 12 + static_cast<std::size_t>(length);
    }
    return {};
  }
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '6')) {
    return "cannot decode: not a PNG or binary PGM/PPM (P5/P6) image";
  }
  // PNM header: magic, width, height, maxval as decimal tokens separated by whitespace and
  // # comments, then exactly one whitespace byte before the pixel data.
  std::size_t at = 2;
  std::int64_t values[3] = {0, 0, 0};
  for (std::int64_t& value : values) {
    while (at < bytes.size()) {
      if (std::isspace(static_cast<unsigned char>(bytes[at]))) {
        ++at;
      } else if (bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n') ++at;
      } else {
        break;
      }
    }
    if (at >= bytes.size() || !std::isdigit(static_cast<unsigned char>(bytes[at]))) {
      return "malformed PGM/PPM header (expected width, height and maxval)";
    }
    while (at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at]))) {
      value = value * 10 + (bytes[at] - '0');
      if (value > 1000000000) return "PGM/PPM header value too large";
      ++at;
    }
  }
  if (at >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[at]))) {
    return "malformed PGM/PPM header (no pixel data after maxval)";
  }
  ++at;
  header->width = values[0];
  header->height = values[1];
  const std::int64_t maxval = values[2];
  if (maxval < 1 || maxval > 65535) {
    return "PGM/PPM maxval " + std::to_string(maxval) + " is outside [1, 65535]";
  }
  const int channels = bytes[1] == '6' ? 3 : 1;
  header->raw_bytes = static_cast<double>(header->width) * static_cast<double>(header->height) *
                      channels * (maxval > 255 ? 2 : 1);
  if (header->width > 0 && header->height > 0 && header->width <= kMaxPixelsPerSide &&
      header->height <= kMaxPixelsPerSide && header->width * header->height <= kMaxPixels) {
    const std::int64_t have = static_cast<std::int64_t>(bytes.size() - at);
    if (static_cast<double>(have) < header->raw_bytes) {
      return "truncated PGM/PPM: " + std::to_string(have) + " bytes of pixel data, " +
             std::to_string(static_cast<std::int64_t>(header->raw_bytes)) + " expected for " +
             std::to_string(header->width) + " x " + std::to_string(header->height);
    }
  }
  return {};
}

}  // namespace

OccupancyGrid loadMapServerMap(const std::string& yaml_path) {
  const std::string text = readConfigText(yaml_path, "map file");
  checkYamlShape(yaml_path, text);
  std::map<std::string, SourceLocation> locations;
  YamlReader reader(yaml_path, &locations);
  const YAML::Node root = loadOneYamlDocument(
      yaml_path, text, "map file",
      "image, resolution, origin, negate, occupied_thresh and free_thresh");
  reader.record("", root);
  const YamlSection yaml = reader.section(
      root, "", {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"});

  double resolution = 0.0;
  yaml.readRequired("resolution", &resolution);
  if (!(resolution > 0.0)) {
    reader.fail("resolution", "must be > 0, got " + formatNumber(resolution));
  }

  const YAML::Node origin_node = yaml.require("origin");
  if (!origin_node.IsSequence() || origin_node.size() != 3) {
    reader.fail("origin", "expected [x, y, yaw] (a list of 3 numbers), got " + describe(origin_node));
  }
  const std::vector<YAML::Node> origin_items = reader.list(origin_node, "origin");
  Eigen::Vector3d origin_pose;
  for (int i = 0; i < 3; ++i) reader.parse(origin_items[i], elementPath("origin", i), &origin_pose[i]);
  const Eigen::Vector2d origin = origin_pose.head<2>();
  if (std::abs(origin_pose[2]) > 1e-12) {
    reader.fail(elementPath("origin", 2),
                "yaw " + formatNumber(origin_pose[2]) + " is not supported; only yaw 0 is");
  }

  // map_server writes negate as 0/1; YAML booleans are accepted as well.
  const YAML::Node negate_node = yaml.require("negate");
  bool negate = false;
  if (negate_node.IsScalar() && !isQuoted(negate_node) &&
      (negate_node.Scalar() == "0" || negate_node.Scalar() == "1")) {
    negate = negate_node.Scalar() == "1";
  } else if (!scalarValue(negate_node, &negate).empty()) {
    reader.fail("negate", "expected 0 or 1 (or true/false), got " + describe(negate_node));
  }
  double occupied_thresh = 0.0;
  double free_thresh = 0.0;
  yaml.readRequired("occupied_thresh", &occupied_thresh);
  yaml.readRequired("free_thresh", &free_thresh);
  for (const auto& [key, value] : {std::pair<const char*, double>{"occupied_thresh", occupied_thresh},
                                   {"free_thresh", free_thresh}}) {
    if (value < 0.0 || value > 1.0) {
      reader.fail(key, "must be in [0, 1], got " + formatNumber(value));
    }
  }
  if (free_thresh > occupied_thresh) {
    reader.fail("free_thresh", "must not exceed occupied_thresh = " + formatNumber(occupied_thresh) +
                                   ", got " + formatNumber(free_thresh));
  }
  if (yaml.has("mode")) {
    // Both give the same boolean grid (unknown is occupied); raw has no thresholds.
    reader.choice<int>(yaml.get("mode"), "mode", {{"trinary", 0}, {"scale", 1}});
  }

  std::string image;
  yaml.readRequired("image", &image);
  if (image.empty()) reader.fail("image", "must name an image file");
  fs::path image_path(image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  std::error_code ec;
  if (!fs::is_regular_file(image_path, ec)) {
    reader.fail("image", "image file '" + image_path.string() + "' not found");
  }

  auto image_fail = [&](const std::string& message) {
    reader.fail("image", "'" + image_path.string() + "': " + message);
  };
  const std::uintmax_t file_bytes = fs::file_size(image_path, ec);
  if (ec) image_fail("cannot read: " + ec.message());
  if (file_bytes > kMaxImageBytes) {
    image_fail(std::to_string(file_bytes) + " bytes; at most " + std::to_string(kMaxImageBytes) +
               " are read");
  }
  std::string bytes;
  {
    std::ifstream in(image_path, std::ios::binary);
    if (!in) image_fail("cannot open for reading");
    bytes.resize(static_cast<std::size_t>(file_bytes));
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (static_cast<std::uintmax_t>(in.gcount()) != file_bytes) image_fail("cannot read");
  }
  ImageHeader header;
  if (const std::string problem = readImageHeader(bytes, &header); !problem.empty()) {
    image_fail(problem);
  }
  if (header.width <= 0 || header.height <= 0) {
    image_fail("empty image (" + std::to_string(header.width) + " x " +
               std::to_string(header.height) + " pixels)");
  }
  if (header.width > kMaxPixelsPerSide || header.height > kMaxPixelsPerSide ||
      header.width * header.height > kMaxPixels) {
    image_fail(std::to_string(header.width) + " x " + std::to_string(header.height) +
               " pixels; at most " + std::to_string(kMaxPixelsPerSide) + " per side and " +
               std::to_string(kMaxPixels) + " in total are allowed");
  }
  if (header.png && static_cast<double>(file_bytes) * kMaxDeflateRatio < header.raw_bytes) {
    image_fail("truncated or corrupt PNG: " + std::to_string(file_bytes) +
               " bytes cannot hold " + std::to_string(header.width) + " x " +
               std::to_string(header.height) + " pixels");
  }

  int width = 0;
  int height = 0;
  int channels_in_file = 0;
  const std::unique_ptr<unsigned char, StbiDeleter> pixels(stbi_load_from_memory(
      reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<int>(bytes.size()), &width,
      &height, &channels_in_file, 1));
  if (!pixels) {
    const char* reason = stbi_failure_reason();
    image_fail(std::string("cannot decode: ") + (reason ? reason : "unknown"));
  }
  if (width != header.width || height != header.height) {
    image_fail("decoded size differs from the header");
  }

  OccupancyGrid grid(origin, resolution, width, height);
  for (int row = 0; row < height; ++row) {
    const int iy = height - 1 - row;  // image row 0 is the top of the map
    for (int ix = 0; ix < width; ++ix) {
      const double v = pixels.get()[static_cast<std::size_t>(row) * width + ix];
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      // Free only below free_thresh: occupied (p > occupied_thresh) and unknown both block.
      grid.setOccupied(ix, iy, !(p < free_thresh));
    }
  }
  return grid;
}

}  // namespace riskplan
