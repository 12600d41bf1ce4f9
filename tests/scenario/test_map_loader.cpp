#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/map_server_map.h"

namespace riskplan {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kTolerance = 1e-12;

std::string mapPath(const std::string& name) {
  return std::string(RISKPLAN_SOURCE_DIR) + "/data/maps/" + name;
}

// data/maps/make_maps.py: black block at image columns 5..8, rows 1..3 (grid iy 6..8), one
// black pixel at column 15, row 8 (iy 1), one unknown (grey 205) pixel at column 0, row 0
// (iy 9); white elsewhere. 20 × 10 px, 0.1 m, origin (−1, 2).
bool blackInSmallMap(int ix, int iy) {
  return (ix >= 5 && ix <= 8 && iy >= 6 && iy <= 8) || (ix == 15 && iy == 1);
}
bool unknownInSmallMap(int ix, int iy) { return ix == 0 && iy == 9; }

int countOccupied(const OccupancyGrid& grid) {
  int n = 0;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) n += grid.occupied(ix, iy);
  }
  return n;
}

TEST(MapLoaderTest, SmallMapGeometry) {
  const OccupancyGrid grid = loadMapServerMap(mapPath("test_small.yaml"));
  EXPECT_EQ(grid.width(), 20);
  EXPECT_EQ(grid.height(), 10);
  EXPECT_NEAR(grid.resolution(), 0.1, kTolerance);
  EXPECT_NEAR(grid.origin().x(), -1.0, kTolerance);
  EXPECT_NEAR(grid.origin().y(), 2.0, kTolerance);
}

TEST(MapLoaderTest, SmallMapOccupancyWithImageRowZeroAtTheTop) {
  const OccupancyGrid grid = loadMapServerMap(mapPath("test_small.yaml"));
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      EXPECT_EQ(grid.occupied(ix, iy), blackInSmallMap(ix, iy) || unknownInSmallMap(ix, iy))
          << ix << ", " << iy;
    }
  }
  // Spelled out: the block sits in the top half (image rows 1..3), not the bottom.
  EXPECT_TRUE(grid.occupied(5, 8));
  EXPECT_FALSE(grid.occupied(5, 1));
  EXPECT_TRUE(grid.occupied(15, 1));
  EXPECT_FALSE(grid.occupied(15, 8));
  EXPECT_TRUE(grid.occupied(0, 9));  // unknown counts as occupied
  EXPECT_FALSE(grid.occupied(0, 0));
  EXPECT_EQ(countOccupied(grid), 14);
}

TEST(MapLoaderTest, NegateFlipsBlackAndWhite) {
  const OccupancyGrid grid = loadMapServerMap(mapPath("test_small_negate.yaml"));
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      // Grey 205 gives p = 205/255 = 0.80 under negate: occupied as well.
      EXPECT_EQ(grid.occupied(ix, iy), !blackInSmallMap(ix, iy)) << ix << ", " << iy;
    }
  }
  EXPECT_EQ(countOccupied(grid), 200 - 13);
}

TEST(MapLoaderTest, InvertedPngWithNegateEqualsTheOriginal) {
  const OccupancyGrid original = loadMapServerMap(mapPath("test_small.yaml"));
  const OccupancyGrid inverted = loadMapServerMap(mapPath("test_small_inverted.yaml"));
  ASSERT_EQ(inverted.width(), original.width());
  ASSERT_EQ(inverted.height(), original.height());
  for (int iy = 0; iy < original.height(); ++iy) {
    for (int ix = 0; ix < original.width(); ++ix) {
      EXPECT_EQ(inverted.occupied(ix, iy), original.occupied(ix, iy)) << ix << ", " << iy;
    }
  }
}

TEST(MapLoaderTest, CorridorMapHasAWallWithTwoGaps) {
  const OccupancyGrid grid = loadMapServerMap(mapPath("corridor.yaml"));
  EXPECT_EQ(grid.width(), 200);
  EXPECT_EQ(grid.height(), 200);
  EXPECT_NEAR(grid.resolution(), 0.05, kTolerance);
  EXPECT_NEAR(grid.origin().norm(), 0.0, kTolerance);
  auto occupied_at = [&grid](double x, double y) {
    return grid.occupied(static_cast<int>(x / 0.05), static_cast<int>(y / 0.05));
  };
  EXPECT_TRUE(occupied_at(1.0, 5.0));
  EXPECT_TRUE(occupied_at(5.0, 4.6));
  EXPECT_TRUE(occupied_at(9.5, 5.4));
  EXPECT_FALSE(occupied_at(2.75, 5.0));  // gap 1
  EXPECT_FALSE(occupied_at(7.25, 5.0));  // gap 2
  EXPECT_FALSE(occupied_at(1.0, 1.0));   // start region
  EXPECT_FALSE(occupied_at(9.0, 9.0));   // goal region
  EXPECT_FALSE(occupied_at(5.0, 4.3));
  EXPECT_FALSE(occupied_at(5.0, 5.7));
  // 20 wall rows of 200 cells, minus two 30-cell gaps.
  EXPECT_EQ(countOccupied(grid), 20 * (200 - 60));
}

// Writes YAML files next to (a copy of) the small map image in a fresh temporary directory.
class MapLoaderErrorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("riskplan_map_loader_" + std::string(info->name()) + "_" +
                                        std::to_string(static_cast<long>(::getpid())));
    fs::create_directories(dir_);
    fs::copy_file(mapPath("test_small.pgm"), dir_ / "small.pgm",
                  fs::copy_options::overwrite_existing);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  // Message of the std::runtime_error loadMapServerMap throws (fails the test otherwise).
  static std::string errorOf(const std::string& yaml_path) {
    try {
      loadMapServerMap(yaml_path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    ADD_FAILURE() << "no error for " << yaml_path;
    return "";
  }

  fs::path dir_;
};

const char kValidYaml[] =
    "image: small.pgm\n"
    "resolution: 0.1\n"
    "origin: [-1.0, 2.0, 0.0]\n"
    "negate: 0\n"
    "occupied_thresh: 0.65\n"
    "free_thresh: 0.196\n";

std::string replaceLine(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("replaceLine: '" + from + "' not found");
  return text.replace(at, from.size(), to);
}

TEST_F(MapLoaderErrorTest, ValidCopyLoadsWithTheImageResolvedRelativeToTheYaml) {
  const OccupancyGrid grid = loadMapServerMap(write("ok.yaml", kValidYaml));
  EXPECT_EQ(grid.width(), 20);
  EXPECT_TRUE(grid.occupied(5, 8));
}

TEST_F(MapLoaderErrorTest, MissingKeyNamesFileAndKey) {
  const std::string path = write("missing.yaml", replaceLine(kValidYaml, "resolution: 0.1\n", ""));
  EXPECT_THAT(errorOf(path),
              AllOf(HasSubstr(path + ":1:"), HasSubstr("resolution: missing")));
}

TEST_F(MapLoaderErrorTest, NonPositiveResolutionIsRejectedWithItsLine) {
  const std::string path =
      write("bad_res.yaml", replaceLine(kValidYaml, "resolution: 0.1", "resolution: -0.1"));
  EXPECT_THAT(errorOf(path), AllOf(HasSubstr(path + ":2:1: resolution: must be > 0")));
  const std::string zero =
      write("zero_res.yaml", replaceLine(kValidYaml, "resolution: 0.1", "resolution: 0"));
  EXPECT_THAT(errorOf(zero), HasSubstr("resolution: must be > 0"));
}

TEST_F(MapLoaderErrorTest, WrongTypesAreRejected) {
  const std::string text =
      write("text_res.yaml", replaceLine(kValidYaml, "resolution: 0.1", "resolution: fine"));
  EXPECT_THAT(errorOf(text), AllOf(HasSubstr(":2:1: resolution: "), HasSubstr("number")));
  const std::string origin =
      write("origin.yaml", replaceLine(kValidYaml, "[-1.0, 2.0, 0.0]", "[-1.0, 2.0]"));
  EXPECT_THAT(errorOf(origin), AllOf(HasSubstr(":3:1: origin: "), HasSubstr("[x, y, yaw]")));
  const std::string negate =
      write("negate.yaml", replaceLine(kValidYaml, "negate: 0", "negate: 2"));
  EXPECT_THAT(errorOf(negate), AllOf(HasSubstr(":4:1: negate: "), HasSubstr("0 or 1")));
  const std::string list =
      write("image_list.yaml", replaceLine(kValidYaml, "image: small.pgm", "image: [a, b]"));
  EXPECT_THAT(errorOf(list), AllOf(HasSubstr(":1:1: image: "), HasSubstr("string")));
}

TEST_F(MapLoaderErrorTest, NonZeroYawIsRejected) {
  const std::string path =
      write("yaw.yaml", replaceLine(kValidYaml, "[-1.0, 2.0, 0.0]", "[-1.0, 2.0, 0.5]"));
  EXPECT_THAT(errorOf(path), AllOf(HasSubstr(path + ":3:"), HasSubstr("origin[2]: "), HasSubstr("yaw")));
}

TEST_F(MapLoaderErrorTest, ThresholdsAreRangeChecked) {
  const std::string high =
      write("occ.yaml", replaceLine(kValidYaml, "occupied_thresh: 0.65", "occupied_thresh: 1.5"));
  EXPECT_THAT(errorOf(high), HasSubstr(":5:1: occupied_thresh: must be in [0, 1]"));
  const std::string swapped =
      write("swap.yaml", replaceLine(kValidYaml, "free_thresh: 0.196", "free_thresh: 0.9"));
  EXPECT_THAT(errorOf(swapped), HasSubstr("free_thresh: must not exceed occupied_thresh"));
}

TEST_F(MapLoaderErrorTest, UnsupportedModeAndUnknownKeysAreRejected) {
  const std::string raw = write("raw.yaml", std::string(kValidYaml) + "mode: raw\n");
  EXPECT_THAT(errorOf(raw), AllOf(HasSubstr(":7:1: mode: "), HasSubstr("raw")));
  const std::string scale = write("scale.yaml", std::string(kValidYaml) + "mode: scale\n");
  EXPECT_EQ(loadMapServerMap(scale).width(), 20);
  const std::string typo = write("typo.yaml", std::string(kValidYaml) + "resoluton: 0.1\n");
  EXPECT_THAT(errorOf(typo), AllOf(HasSubstr(":7:1: resoluton: "), HasSubstr("unknown key")));
}

TEST_F(MapLoaderErrorTest, MissingImageNamesTheImage) {
  const std::string path =
      write("no_image.yaml", replaceLine(kValidYaml, "small.pgm", "does_not_exist.pgm"));
  EXPECT_THAT(errorOf(path), AllOf(HasSubstr(path + ":1:1: image: "),
                                   HasSubstr("does_not_exist.pgm"), HasSubstr("not found")));
}

TEST_F(MapLoaderErrorTest, UndecodableImageIsReported) {
  write("garbage.pgm", "this is not an image\n");
  const std::string path =
      write("garbage.yaml", replaceLine(kValidYaml, "small.pgm", "garbage.pgm"));
  EXPECT_THAT(errorOf(path),
              AllOf(HasSubstr("image: "), HasSubstr("garbage.pgm"), HasSubstr("decode")));
}

TEST_F(MapLoaderErrorTest, MissingOrMalformedYamlFile) {
  const std::string missing = (dir_ / "nope.yaml").string();
  EXPECT_THAT(errorOf(missing), HasSubstr(missing));
  const std::string syntax = write("syntax.yaml", "image: [unclosed\nresolution: 0.1\n");
  EXPECT_THAT(errorOf(syntax), AllOf(HasSubstr(syntax), HasSubstr("YAML syntax error")));
  const std::string scalar = write("scalar.yaml", "just a string\n");
  EXPECT_THAT(errorOf(scalar), AllOf(HasSubstr(scalar), HasSubstr("expected a map")));
}

}  // namespace
}  // namespace riskplan
