#include "core/io/map_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/common/testing/scratch_dir.h"
#include "core/grid/occupancy_percent.h"

namespace sonarfleet::io {
namespace {

namespace fs = std::filesystem;
using grid::CellState;
using grid::GridGeometry;
using grid::OccupancyGrid;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr char kValidYaml[] =
    "image: ok.pgm\n"
    "resolution: 0.05\n"
    "origin: [0.0, 0.0, 0.0]\n"
    "negate: 0\n"
    "occupied_thresh: 0.65\n"
    "free_thresh: 0.196\n";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// A binary PGM from rows of grey values (row 0 = top of the image).
std::string Pgm(const std::vector<std::vector<uint8_t>>& rows) {
  std::string s =
      "P5\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n255\n";
  for (const auto& row : rows) s.append(row.begin(), row.end());
  return s;
}

class MapIoTest : public ::testing::Test {
 protected:
  // Every test here works in the folder: stop at once if there is none.
  void SetUp() override { ASSERT_FALSE(dir_.path().empty()); }

  std::string Path(const std::string& name) const { return dir_.Path(name); }
  std::string Write(const std::string& name, const std::string& content) const {
    return dir_.Write(name, content);
  }

  testing_support::ScratchDir dir_{"sonarfleet_map_io_"};
};

// 7 x 5 cells off the origin, with every state and graded values inside each state.
OccupancyGrid MakeGrid(const grid::OccupancyGridOptions& options = {}) {
  GridGeometry g;
  g.resolution_m = 0.05;
  g.origin = geometry::Pose2(-12.35, 4.2, 0.3);
  g.width = 7;
  g.height = 5;
  OccupancyGrid grid(g, options);
  const double p[] = {-1.0, 0.99, 0.01, 0.4, 0.8, 0.15, 0.66, 0.19, 0.5};
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const double v = p[(cx + 3 * cy) % 9];
      if (v >= 0.0) grid.SetProbability(cx, cy, v);
    }
  }
  return grid;
}

void ExpectSameStates(const OccupancyGrid& a, const OccupancyGrid& b) {
  ASSERT_TRUE(a.geometry() == b.geometry());
  int counts[3] = {0, 0, 0};
  for (int cy = 0; cy < a.height(); ++cy) {
    for (int cx = 0; cx < a.width(); ++cx) {
      EXPECT_EQ(a.State(cx, cy), b.State(cx, cy)) << "cell " << cx << "," << cy;
      ++counts[static_cast<int>(a.State(cx, cy))];
    }
  }
  // A round trip of a one-state grid would prove little.
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
}

TEST_F(MapIoTest, TrinaryPgmRoundTrip) {
  const OccupancyGrid grid = MakeGrid();
  const std::string yaml = Path("map.yaml");
  const Status saved = SaveRosMap(grid, yaml);
  ASSERT_TRUE(saved.ok()) << saved.error();

  const std::string pgm = ReadAll(Path("map.pgm"));
  ASSERT_THAT(pgm, StartsWith("P5"));
  const std::string pixels = pgm.substr(pgm.size() - 35);
  for (unsigned char v : pixels) EXPECT_TRUE(v == 0 || v == 254 || v == 205) << int(v);
  EXPECT_THAT(ReadAll(yaml), HasSubstr("origin: [-12.35, 4.2, 0.3]"));

  const Result<RosMap> loaded = LoadRosMap(yaml);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ExpectSameStates(grid, loaded->grid);
  EXPECT_EQ(loaded->meta.image, "map.pgm");
  EXPECT_EQ(loaded->meta.image_path, Path("map.pgm"));
  EXPECT_EQ(loaded->meta.mode, RosMapMode::kTrinary);
  EXPECT_FALSE(loaded->meta.negate);
  EXPECT_EQ(loaded->meta.occupied_thresh, 0.65);
  EXPECT_EQ(loaded->meta.free_thresh, 0.196);
  EXPECT_EQ(loaded->meta.format_version, kRosMapFormatVersion);
}

TEST_F(MapIoTest, TrinaryPngRoundTrip) {
  const OccupancyGrid grid = MakeGrid();
  SaveRosMapOptions options;
  options.format = RosMapImageFormat::kPng;
  const Status saved = SaveRosMap(grid, Path("map.yaml"), options);
  ASSERT_TRUE(saved.ok()) << saved.error();
  EXPECT_EQ(ReadAll(Path("map.png")).substr(1, 3), "PNG");
  const Result<RosMap> loaded = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ExpectSameStates(grid, loaded->grid);
}

TEST_F(MapIoTest, TrinaryRoundTripWithOtherThresholds) {
  const OccupancyGrid grid = MakeGrid();
  SaveRosMapOptions options;
  options.occupied_thresh = 0.9;
  options.free_thresh = 0.05;
  ASSERT_TRUE(SaveRosMap(grid, Path("map.yaml"), options).ok());
  const Result<RosMap> loaded = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_EQ(loaded->meta.occupied_thresh, 0.9);
  ExpectSameStates(grid, loaded->grid);
}

// Every percent 0..100 plus unknown cells, through a scale-mode PNG.
OccupancyGrid PercentRamp() {
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = geometry::Pose2(3.0, -7.5, 0.0);
  g.width = 17;
  g.height = 7;
  std::vector<int8_t> cells(g.num_cells());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<int8_t>(i % 103) - 2;
  return grid::FromOccupancyPercent(g, cells);
}

TEST_F(MapIoTest, ScalePngRoundTripKeepsStatesAndValues) {
  const OccupancyGrid grid = PercentRamp();
  SaveRosMapOptions options;
  options.format = RosMapImageFormat::kPng;
  options.mode = RosMapMode::kScale;
  const Status saved = SaveRosMap(grid, Path("ramp.yaml"), options);
  ASSERT_TRUE(saved.ok()) << saved.error();
  const Result<RosMap> loaded = LoadRosMap(Path("ramp.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_EQ(loaded->meta.mode, RosMapMode::kScale);
  ExpectSameStates(grid, loaded->grid);
  // One grey level moves the scaled percent by 98 / (255 * (0.65 - 0.196)) < 1, so every
  // value comes back within one percent; unknown stays unknown.
  const std::vector<int8_t> before = grid::ToOccupancyPercent(grid);
  const std::vector<int8_t> after = grid::ToOccupancyPercent(loaded->grid);
  for (size_t i = 0; i < before.size(); ++i) {
    if (before[i] < 0) {
      EXPECT_EQ(after[i], before[i]) << i;
    } else {
      EXPECT_NEAR(after[i], before[i], 1) << i;
    }
  }
}

TEST_F(MapIoTest, RawPgmRoundTripIsExact) {
  const OccupancyGrid grid = PercentRamp();
  SaveRosMapOptions options;
  options.mode = RosMapMode::kRaw;
  ASSERT_TRUE(SaveRosMap(grid, Path("raw.yaml"), options).ok());
  const Result<RosMap> loaded = LoadRosMap(Path("raw.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ExpectSameStates(grid, loaded->grid);
  EXPECT_EQ(grid::ToOccupancyPercent(loaded->grid), grid::ToOccupancyPercent(grid));
}

TEST_F(MapIoTest, ImageTopLeftIsTheTopLeftCellOfTheMap) {
  Write("ok.pgm", Pgm({{0, 254, 254}, {254, 254, 205}}));
  Write("map.yaml", Replace(kValidYaml, "[0.0, 0.0, 0.0]", "[1.0, 2.0, 0.0]"));
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  const OccupancyGrid& grid = map->grid;
  ASSERT_EQ(grid.width(), 3);
  ASSERT_EQ(grid.height(), 2);
  EXPECT_EQ(grid.State(0, 1), CellState::kOccupied);  // image (row 0, col 0)
  EXPECT_EQ(grid.State(2, 0), CellState::kUnknown);   // image (row 1, col 2)
  EXPECT_EQ(grid.State(0, 0), CellState::kFree);
  EXPECT_EQ(grid.State(2, 1), CellState::kFree);
  // The same pixel in the map frame: the origin is the lower-left corner of the image.
  EXPECT_EQ(grid.StateAt({1.0 + 0.025, 2.0 + 0.075}), CellState::kOccupied);
  EXPECT_EQ(grid.StateAt({1.0 + 0.125, 2.0 + 0.025}), CellState::kUnknown);
}

TEST_F(MapIoTest, NegateSwapsBlackAndWhite) {
  Write("ok.pgm", Pgm({{0, 254, 205}}));
  for (const char* negate : {"1", "true"}) {
    SCOPED_TRACE(negate);
    Write("map.yaml", Replace(kValidYaml, "negate: 0", std::string("negate: ") + negate));
    const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
    ASSERT_TRUE(map.ok()) << map.error();
    EXPECT_TRUE(map->meta.negate);
    // p = v / 255: 0 -> free, 254 and 205 (p = 0.80) -> occupied.
    EXPECT_EQ(map->grid.State(0, 0), CellState::kFree);
    EXPECT_EQ(map->grid.State(1, 0), CellState::kOccupied);
    EXPECT_EQ(map->grid.State(2, 0), CellState::kOccupied);
  }
}

TEST_F(MapIoTest, ColourIsAveragedLikeMapServer) {
  // OpenCV order is BGR. Means: 85 -> p = 0.667 occupied, 170 -> p = 0.333 unknown.
  cv::Mat image(1, 3, CV_8UC3);
  image.at<cv::Vec3b>(0, 0) = {255, 0, 0};
  image.at<cv::Vec3b>(0, 1) = {0, 255, 255};
  image.at<cv::Vec3b>(0, 2) = {255, 255, 255};
  ASSERT_TRUE(cv::imwrite(Path("ok.png"), image));
  Write("map.yaml", Replace(kValidYaml, "ok.pgm", "ok.png"));
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(map->grid.State(0, 0), CellState::kOccupied);
  EXPECT_EQ(map->grid.State(1, 0), CellState::kUnknown);
  EXPECT_EQ(map->grid.State(2, 0), CellState::kFree);
}

TEST_F(MapIoTest, TrinaryAveragesAlphaInLikeMapServer) {
  cv::Mat image(1, 2, CV_8UC4);
  image.at<cv::Vec4b>(0, 0) = {254, 254, 254, 255};  // opaque white: free
  image.at<cv::Vec4b>(0, 1) = {254, 254, 254, 0};    // mean 190.5: p = 0.253, unknown
  ASSERT_TRUE(cv::imwrite(Path("ok.png"), image));
  Write("map.yaml", Replace(kValidYaml, "ok.pgm", "ok.png"));
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(map->grid.State(0, 0), CellState::kFree);
  EXPECT_EQ(map->grid.State(1, 0), CellState::kUnknown);
}

TEST_F(MapIoTest, ScaleModeValuesAndTransparency) {
  cv::Mat image(1, 4, CV_8UC4);
  image.at<cv::Vec4b>(0, 0) = {200, 200, 200, 255};  // p = 0.2157, in between
  image.at<cv::Vec4b>(0, 1) = {150, 150, 150, 0};    // transparent, in between
  image.at<cv::Vec4b>(0, 2) = {0, 0, 0, 0};          // transparent but black
  image.at<cv::Vec4b>(0, 3) = {150, 150, 150, 1};    // barely opaque counts as opaque
  ASSERT_TRUE(cv::imwrite(Path("ok.png"), image));
  Write("map.yaml", Replace(kValidYaml, "ok.pgm", "ok.png") + "mode: scale\n");
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  const std::vector<int8_t> percent = grid::ToOccupancyPercent(map->grid);
  // image_loader.cpp: 1 + 98 * (0.2157 - 0.196) / (0.65 - 0.196) = 5.25 -> 5 (the ROS wiki's
  // 99 * ratio and nav2's rint(100 * ratio) would both give 4).
  EXPECT_EQ(percent[0], 5);
  EXPECT_EQ(percent[1], grid::kPercentUnknown);
  EXPECT_EQ(percent[2], 100);  // thresholds are applied before transparency
  // p = 105 / 255: 1 + 98 * 0.4752 = 47.6 -> 47.
  EXPECT_EQ(percent[3], 47);
}

TEST_F(MapIoTest, RawModeTakesTheGreyValueAsPercent) {
  Write("ok.pgm", Pgm({{0, 37, 100, 101, 255}}));
  Write("map.yaml", std::string(kValidYaml) + "mode: raw\n");
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(grid::ToOccupancyPercent(map->grid),
            (std::vector<int8_t>{0, 37, 100, grid::kPercentUnknown, grid::kPercentUnknown}));
}

TEST_F(MapIoTest, SixteenBitImagesAreScaledTo8Bit) {
  cv::Mat image(1, 3, CV_16UC1);
  image.at<uint16_t>(0, 0) = 0;
  image.at<uint16_t>(0, 1) = 65535;
  image.at<uint16_t>(0, 2) = 205 * 257;
  ASSERT_TRUE(cv::imwrite(Path("ok.png"), image));
  Write("map.yaml", Replace(kValidYaml, "ok.pgm", "ok.png"));
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(map->grid.State(0, 0), CellState::kOccupied);
  EXPECT_EQ(map->grid.State(1, 0), CellState::kFree);
  EXPECT_EQ(map->grid.State(2, 0), CellState::kUnknown);
}

TEST_F(MapIoTest, ImagePathIsRelativeToTheYamlOrAbsolute) {
  fs::create_directories(Path("maps/img"));
  Write("maps/img/ok.pgm", Pgm({{0}}));
  Write("maps/rel.yaml", Replace(kValidYaml, "ok.pgm", "img/ok.pgm"));
  Write("abs.yaml", Replace(kValidYaml, "ok.pgm", Path("maps/img/ok.pgm")));
  for (const char* yaml : {"maps/rel.yaml", "abs.yaml"}) {
    const Result<RosMap> map = LoadRosMap(Path(yaml));
    ASSERT_TRUE(map.ok()) << map.error();
    EXPECT_EQ(fs::path(map->meta.image_path), fs::path(Path("maps/img/ok.pgm")));
    EXPECT_TRUE(map->grid.IsOccupied(0, 0));
  }
}

TEST_F(MapIoTest, GridOptionsAreThoseOfTheCaller) {
  Write("ok.pgm", Pgm({{0, 254}}));
  Write("map.yaml", kValidYaml);
  grid::OccupancyGridOptions options;
  options.log_odds_max = 2.f;
  options.log_odds_min = -1.f;
  const Result<RosMap> map = LoadRosMap(Path("map.yaml"), options);
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(map->grid.LogOdds(0, 0), 2.f);
  EXPECT_EQ(map->grid.LogOdds(1, 0), -1.f);
}

struct BadFileCase {
  const char* name;
  std::string yaml;     // written as map.yaml unless empty
  std::string problem;  // expected in the message
};

TEST_F(MapIoTest, BadYamlIsAnErrorNamingFileAndProblem) {
  Write("ok.pgm", Pgm({{0, 254}}));
  const std::string valid = kValidYaml;
  const std::vector<BadFileCase> cases = {
      {"syntax", "image: ok.pgm\nresolution: [0.05\n", "YAML syntax error at line"},
      {"empty file", "", "file is empty"},
      {"not a map", "- image\n- resolution\n", "expected a mapping"},
      {"unknown key", Replace(valid, "resolution:", "resolutoin:"), "unknown key 'resolutoin'"},
      {"duplicate key", valid + "resolution: 0.1\n", "duplicate key 'resolution'"},
      {"missing image", Replace(valid, "image: ok.pgm\n", ""), "image: missing required key"},
      {"empty image", Replace(valid, "image: ok.pgm", "image: ''"), "image: must not be empty"},
      {"missing resolution", Replace(valid, "resolution: 0.05\n", ""),
       "resolution: missing required key"},
      {"missing origin", Replace(valid, "origin: [0.0, 0.0, 0.0]\n", ""),
       "origin: missing required key"},
      {"missing negate", Replace(valid, "negate: 0\n", ""), "negate: missing required key"},
      {"missing occupied", Replace(valid, "occupied_thresh: 0.65\n", ""),
       "occupied_thresh: missing required key"},
      {"missing free", Replace(valid, "free_thresh: 0.196\n", ""),
       "free_thresh: missing required key"},
      {"resolution type", Replace(valid, "0.05", "fine"), "resolution: wrong type"},
      {"resolution list", Replace(valid, "0.05", "[0.05]"), "resolution: wrong type"},
      {"negative resolution", Replace(valid, "0.05", "-0.05"),
       "resolution: must be a positive number"},
      {"zero resolution", Replace(valid, "0.05", "0"), "resolution: must be a positive number"},
      {"nan resolution", Replace(valid, "0.05", ".nan"), "resolution: must be a positive number"},
      {"origin length", Replace(valid, "[0.0, 0.0, 0.0]", "[0.0, 0.0]"),
       "origin: expected a list of 3 numbers"},
      {"origin type", Replace(valid, "[0.0, 0.0, 0.0]", "[a, b, c]"), "origin: expected numbers"},
      {"origin scalar", Replace(valid, "[0.0, 0.0, 0.0]", "0.0"),
       "origin: expected a list of 3 numbers"},
      {"negate value", Replace(valid, "negate: 0", "negate: 2"), "negate: must be 0 or 1"},
      {"negate type", Replace(valid, "negate: 0", "negate: maybe"), "negate: wrong type"},
      {"occupied > 1", Replace(valid, "0.65", "1.5"), "occupied_thresh: must be in [0, 1]"},
      {"free < 0", Replace(valid, "0.196", "-0.1"), "free_thresh: must be in [0, 1]"},
      {"free type", Replace(valid, "0.196", "low"), "free_thresh: wrong type"},
      {"free >= occupied", Replace(valid, "0.196", "0.65"),
       "free_thresh: must be below occupied_thresh"},
      {"unknown mode", valid + "mode: fancy\n", "mode: unknown mode 'fancy'"},
      {"version", valid + "sonarfleet_format_version: 2\n", "unsupported version 2"},
  };
  for (const BadFileCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string yaml = Write("map.yaml", c.yaml);
    const Result<RosMap> map = LoadRosMap(yaml);
    ASSERT_FALSE(map.ok());
    EXPECT_THAT(map.error(), StartsWith(yaml + ": "));
    EXPECT_THAT(map.error(), HasSubstr(c.problem));
  }
}

TEST_F(MapIoTest, UnknownKeyMessageIsExact) {
  Write("ok.pgm", Pgm({{0}}));
  const std::string yaml = Write("x.yaml", std::string(kValidYaml) + "colour: red\n");
  const Result<RosMap> map = LoadRosMap(yaml);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.error(), yaml + ": unknown key 'colour'");
}

TEST_F(MapIoTest, MissingYamlIsAnError) {
  const Result<RosMap> map = LoadRosMap(Path("nope.yaml"));
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.error(), StartsWith(Path("nope.yaml") + ": "));
  EXPECT_THAT(map.error(), HasSubstr("cannot open"));
}

TEST_F(MapIoTest, BadImageIsAnErrorNamingBothFiles) {
  // A valid 10 x 10 PGM and PNG to cut short.
  const std::string full_pgm =
      Pgm(std::vector<std::vector<uint8_t>>(10, std::vector<uint8_t>(10, 7)));
  cv::Mat png_image(40, 40, CV_8UC1);
  cv::randu(png_image, 0, 255);  // incompressible, so half the file is half the pixels
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", png_image, png));
  fs::create_directories(Path("folder.pgm"));

  const std::vector<std::pair<std::string, std::string>> images = {
      {"", "does not exist"},
      {"folder.pgm", "is a directory"},
      {std::string(), "is empty (0 bytes)"},
      {"garbage", "cannot be decoded"},
      {full_pgm.substr(0, full_pgm.size() - 50), "cannot be decoded"},
      {std::string(png.begin(), png.begin() + png.size() / 2), "cannot be decoded"},
      {"P5\n0 0\n255\n", "cannot be decoded"},
  };
  for (size_t i = 0; i < images.size(); ++i) {
    SCOPED_TRACE(images[i].second + " #" + std::to_string(i));
    std::string image_name;
    if (i == 0) {
      image_name = "missing.pgm";
    } else if (i == 1) {
      image_name = "folder.pgm";
    } else {
      image_name = "bad" + std::to_string(i) + ".pgm";
      Write(image_name, images[i].first);
    }
    const std::string yaml = Write("map.yaml", Replace(kValidYaml, "ok.pgm", image_name));
    const Result<RosMap> map = LoadRosMap(yaml);
    ASSERT_FALSE(map.ok());
    EXPECT_THAT(map.error(), StartsWith(yaml + ": image '" + Path(image_name) + "' "));
    EXPECT_THAT(map.error(), HasSubstr(images[i].second));
  }
}

TEST_F(MapIoTest, SaveErrors) {
  const OccupancyGrid grid = MakeGrid();
  {
    const Status s = SaveRosMap(grid, Path("no/such/folder/map.yaml"));
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error(), StartsWith(Path("no/such/folder/map.yaml") + ": "));
    EXPECT_THAT(s.error(), HasSubstr("does not exist"));
  }
  {
    SaveRosMapOptions options;
    options.mode = RosMapMode::kScale;  // with the default PGM
    const Status s = SaveRosMap(grid, Path("map.yaml"), options);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error(), HasSubstr("use PNG"));
  }
  {
    SaveRosMapOptions options;
    options.free_thresh = 0.7;
    const Status s = SaveRosMap(grid, Path("map.yaml"), options);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error(), HasSubstr("free_thresh < occupied_thresh"));
  }
  {
    const Status s = SaveRosMap(OccupancyGrid(GridGeometry()), Path("map.yaml"));
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error(), HasSubstr("empty grid"));
  }
  {
    const Status s = SaveRosMap(grid, Path("map.pgm"));
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error(), HasSubstr("must not end in"));
  }
  EXPECT_FALSE(fs::exists(Path("map.yaml")));
}

// Minimal binary-PGM reader, independent of OpenCV, to check the loader against.
struct RawPgm {
  int width = 0, height = 0, maxval = 0;
  std::string pixels;
};

bool ParsePgm(const std::string& data, RawPgm* pgm) {
  size_t at = 0;
  auto token = [&]() {
    std::string t;
    while (at < data.size()) {
      const char c = data[at];
      if (c == '#') {
        while (at < data.size() && data[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        if (!t.empty()) break;
        ++at;
      } else {
        t += c;
        ++at;
      }
    }
    return t;
  };
  if (token() != "P5") return false;
  pgm->width = std::stoi(token());
  pgm->height = std::stoi(token());
  pgm->maxval = std::stoi(token());
  ++at;  // the single whitespace before the pixels
  pgm->pixels = data.substr(at);
  return static_cast<int>(pgm->pixels.size()) == pgm->width * pgm->height;
}

TEST(MapIoRealDataTest, LoadsTheWillowGarageMap) {
  const fs::path data_dir = SONARFLEET_SHARED_DATA_DIR;
  ASSERT_TRUE(fs::is_directory(data_dir / "maps" / "willow-garage"))
      << "shared data folder " << data_dir / "maps" / "willow-garage"
      << " is missing; CI has it, so this test fails instead of skipping";
  const std::string yaml = (data_dir / "maps/willow-garage/willow-full-0.05.yaml").string();
  const Result<RosMap> map = LoadRosMap(yaml);
  ASSERT_TRUE(map.ok()) << map.error();
  const OccupancyGrid& grid = map->grid;
  EXPECT_EQ(grid.geometry().resolution_m, 0.05);
  EXPECT_EQ(grid.geometry().origin.x, 0.0);
  ASSERT_EQ(grid.width(), 1165);
  ASSERT_EQ(grid.height(), 945);

  // Every cell against map_server's rule applied to the raw bytes.
  RawPgm pgm;
  ASSERT_TRUE(
      ParsePgm(ReadAll((data_dir / "maps/willow-garage/willow-full-0.05.pgm").string()), &pgm));
  ASSERT_EQ(pgm.maxval, 255);
  int mismatches = 0, counts[3] = {0, 0, 0};
  for (int row = 0; row < pgm.height; ++row) {
    for (int col = 0; col < pgm.width; ++col) {
      const int v = static_cast<unsigned char>(pgm.pixels[row * pgm.width + col]);
      const double p = (255 - v) / 255.0;
      const CellState expected = p > 0.65    ? CellState::kOccupied
                                 : p < 0.196 ? CellState::kFree
                                             : CellState::kUnknown;
      const CellState got = grid.State(col, pgm.height - 1 - row);
      mismatches += got != expected;
      ++counts[static_cast<int>(got)];
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Pinned from the file (a histogram of its bytes): occupied, free, unknown.
  EXPECT_EQ(counts[static_cast<int>(CellState::kOccupied)], 13459);
  EXPECT_EQ(counts[static_cast<int>(CellState::kFree)], 549308);
  EXPECT_EQ(counts[static_cast<int>(CellState::kUnknown)], 538158);
}

}  // namespace
}  // namespace sonarfleet::io
