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
// - Unknown keys are rejected so that a misspelt key is not silently ignored.
// - Decoded formats: PNG and binary PNM (P5 PGM, P6 PPM), the formats map_saver writes.
//
// - The image header is checked before anything is decoded: the dimensions against the grid
//   limits that worlds built from primitives get (a 948 KB PNG can hold 30000² pixels), and a
//   PGM/PPM's pixel data against the file length (stb_image does not notice short PNM data;
//   the missing pixels would keep whatever memory held). PNG data is checked by stb's zlib.
// - Duplicate keys are errors (yaml-cpp would keep the first silently).
//
// Every error is a std::runtime_error "path:line: key 'name': message" (line 1-based, from
// the offending node, or from the top-level mapping when a key is missing).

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

#include "riskplan/scenario/map_server_map.h"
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

class MapYamlReader {
 public:
  MapYamlReader(std::string path, YAML::Node root) : path_(std::move(path)), root_(root) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& message) const {
    std::ostringstream os;
    os << path_;
    const YAML::Mark mark = at.Mark();
    if (!mark.is_null()) os << ':' << mark.line + 1;
    os << ": ";
    if (!key.empty()) os << "key '" << key << "': ";
    os << message;
    throw std::runtime_error(os.str());
  }

  YAML::Node require(const std::string& key) const {
    YAML::Node node = root_[key];
    if (!node) fail(root_, key, "missing");
    if (node.IsNull()) fail(node, key, "has no value");
    return node;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "must be a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key, "must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) fail(node, key, "must be finite, got '" + node.Scalar() + "'");
    return value;
  }

  double number(const std::string& key) const { return number(require(key), key); }

  std::string string(const std::string& key) const {
    const YAML::Node node = require(key);
    if (!node.IsScalar()) fail(node, key, "must be a string");
    return node.Scalar();
  }

  // map_server writes negate as 0/1; YAML booleans are accepted as well.
  bool flag(const std::string& key) const {
    const YAML::Node node = require(key);
    if (node.IsScalar()) {
      const std::string& s = node.Scalar();
      if (s == "0") return false;
      if (s == "1") return true;
      try {
        return node.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    fail(node, key, "must be 0 or 1");
  }

  void rejectUnknownAndDuplicateKeys(const std::set<std::string>& known) const {
    std::map<std::string, int> seen;  // key → line where it was first written
    for (const auto& entry : root_) {
      if (!entry.first.IsScalar()) fail(entry.first, "", "keys must be plain names");
      const std::string key = entry.first.Scalar();
      if (known.count(key) == 0) fail(entry.first, key, "unknown key");
      const auto [it, first] = seen.emplace(key, entry.first.Mark().line + 1);
      if (!first) {
        fail(entry.first, key,
             "duplicate key (first written at line " + std::to_string(it->second) + ")");
      }
    }
  }

  const YAML::Node& root() const { return root_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  YAML::Node root_;
};

struct StbiDeleter {
  void operator()(unsigned char* pixels) const { stbi_image_free(pixels); }
};

// The same limits as a grid rasterised from primitives (scenario.cpp).
constexpr std::int64_t kMaxPixelsPerSide = 20000;
constexpr std::int64_t kMaxPixels = 25000000;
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
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << yaml_path;
    if (!e.mark.is_null()) os << ':' << e.mark.line + 1;
    os << ": YAML syntax error: " << e.msg;
    throw std::runtime_error(os.str());
  }
  if (!root.IsMap()) {
    throw std::runtime_error(yaml_path + ": top level must be a mapping of map_server keys");
  }
  const MapYamlReader yaml(yaml_path, root);
  yaml.rejectUnknownAndDuplicateKeys(
      {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"});

  const double resolution = yaml.number("resolution");
  if (!(resolution > 0.0)) yaml.fail(yaml.root()["resolution"], "resolution", "must be positive");

  const YAML::Node origin_node = yaml.require("origin");
  if (!origin_node.IsSequence() || origin_node.size() != 3) {
    yaml.fail(origin_node, "origin", "must be a list [x, y, yaw]");
  }
  const Eigen::Vector2d origin(yaml.number(origin_node[0], "origin"),
                               yaml.number(origin_node[1], "origin"));
  const double yaw = yaml.number(origin_node[2], "origin");
  if (std::abs(yaw) > 1e-12) {
    yaml.fail(origin_node, "origin",
              "yaw " + origin_node[2].Scalar() + " is not supported; only yaw 0 is");
  }

  const bool negate = yaml.flag("negate");
  const double occupied_thresh = yaml.number("occupied_thresh");
  const double free_thresh = yaml.number("free_thresh");
  if (occupied_thresh < 0.0 || occupied_thresh > 1.0) {
    yaml.fail(yaml.root()["occupied_thresh"], "occupied_thresh", "must lie in [0, 1]");
  }
  if (free_thresh < 0.0 || free_thresh > 1.0) {
    yaml.fail(yaml.root()["free_thresh"], "free_thresh", "must lie in [0, 1]");
  }
  if (free_thresh > occupied_thresh) {
    yaml.fail(yaml.root()["free_thresh"], "free_thresh", "must not exceed occupied_thresh");
  }
  if (yaml.root()["mode"]) {
    const std::string mode = yaml.string("mode");
    if (mode != "trinary" && mode != "scale") {
      yaml.fail(yaml.root()["mode"], "mode", "'" + mode + "' is not supported (trinary or scale)");
    }
  }

  const std::string image = yaml.string("image");
  if (image.empty()) yaml.fail(yaml.root()["image"], "image", "must not be empty");
  fs::path image_path(image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  std::error_code ec;
  if (!fs::is_regular_file(image_path, ec)) {
    yaml.fail(yaml.root()["image"], "image", "image file '" + image_path.string() + "' not found");
  }

  const YAML::Node image_node = yaml.root()["image"];
  auto image_fail = [&](const std::string& message) {
    yaml.fail(image_node, "image", "'" + image_path.string() + "': " + message);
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
