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
// Every error is a std::runtime_error "path:line: key 'name': message" (line 1-based, from
// the offending node, or from the top-level mapping when a key is missing).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "riskplan/core/occupancy_grid.h"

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

  void rejectUnknownKeys(const std::set<std::string>& known) const {
    for (const auto& entry : root_) {
      const std::string key = entry.first.Scalar();
      if (known.count(key) == 0) fail(entry.first, key, "unknown key");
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

}  // namespace

OccupancyGrid loadMapServerMap(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(yaml_path + ": cannot open map file");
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
  yaml.rejectUnknownKeys(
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

  int width = 0;
  int height = 0;
  int channels_in_file = 0;
  const std::unique_ptr<unsigned char, StbiDeleter> pixels(
      stbi_load(image_path.string().c_str(), &width, &height, &channels_in_file, 1));
  if (!pixels) {
    const char* reason = stbi_failure_reason();
    yaml.fail(yaml.root()["image"], "image",
              "cannot decode '" + image_path.string() + "': " + (reason ? reason : "unknown"));
  }
  if (width <= 0 || height <= 0) {
    yaml.fail(yaml.root()["image"], "image", "image '" + image_path.string() + "' is empty");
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
