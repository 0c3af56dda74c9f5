#include "core/io/map_io.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <vector>

#include "core/grid/occupancy_percent.h"
#include "core/io/number_text.h"
#include "core/io/yaml_reader.h"

namespace sonarfleet::io {

namespace fs = std::filesystem;

namespace {

constexpr char kVersionKey[] = "sonarfleet_format_version";

// The parameters of one map's pixel -> percent rule.
struct PixelRule {
  RosMapMode mode = RosMapMode::kTrinary;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

// ROS 1 map_server image_loader.cpp: `color_avg` is the mean of the averaged channels on
// a 0..255 scale, `transparent` is alpha == 0 (its `alpha < 1.0` on an int).
int8_t PixelToPercent(double color_avg, bool transparent, const PixelRule& rule) {
  if (rule.negate) color_avg = 255.0 - color_avg;
  if (rule.mode == RosMapMode::kRaw) {
    // map_server stores the truncated mean; above 100 it would wrap around in the int8,
    // nav2 calls it unknown, and so do we.
    const int v = static_cast<int>(color_avg);
    return v <= 100 ? static_cast<int8_t>(v) : grid::kPercentUnknown;
  }
  const double occ = (255.0 - color_avg) / 255.0;
  if (occ > rule.occupied_thresh) return 100;
  if (occ < rule.free_thresh) return 0;
  if (rule.mode == RosMapMode::kTrinary || transparent) return grid::kPercentUnknown;
  const double ratio = (occ - rule.free_thresh) / (rule.occupied_thresh - rule.free_thresh);
  // Truncated like the unsigned char it is assigned to there: 1..99, never 0 or 100.
  return static_cast<int8_t>(1.0 + 98.0 * ratio);
}

// Image (row 0 = top) to cells (row 0 = bottom), channel handling as in image_loader.cpp:
// trinary averages every channel including alpha; scale and raw average the colour
// channels and use alpha only for "transparent". Unlike image_loader.cpp, an image without
// an alpha channel has no transparent pixels (it read the blue channel of RGB as alpha).
template <typename T>
std::vector<int8_t> ImageToPercent(const cv::Mat& image, const PixelRule& rule) {
  const int channels = image.channels();
  const bool has_alpha = channels == 2 || channels == 4;
  const int averaged = rule.mode == RosMapMode::kTrinary || !has_alpha ? channels : channels - 1;
  const double to_255 = 255.0 / std::numeric_limits<T>::max();
  const int width = image.cols, height = image.rows;
  std::vector<int8_t> cells(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row) {
    const T* p = image.ptr<T>(row);
    int8_t* out = &cells[static_cast<size_t>(height - 1 - row) * width];
    for (int col = 0; col < width; ++col, p += channels) {
      double sum = 0.0;
      for (int k = 0; k < averaged; ++k) sum += p[k];
      const bool transparent = has_alpha && p[channels - 1] * to_255 < 1.0;
      out[col] = PixelToPercent(sum * to_255 / averaged, transparent, rule);
    }
  }
  return cells;
}

// Reads and decodes an image; the failure text is the problem only (the caller names the
// files). The bytes are read here rather than by cv::imread so that a missing, empty and
// undecodable file can be told apart.
Result<cv::Mat> ReadImage(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Result<cv::Mat>::Failure("does not exist");
  if (fs::is_directory(path, ec)) return Result<cv::Mat>::Failure("is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<cv::Mat>::Failure("cannot be opened");
  std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Result<cv::Mat>::Failure("read error");
  if (bytes.empty()) return Result<cv::Mat>::Failure("is empty (0 bytes)");
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.cols <= 0 || image.rows <= 0) {
    return Result<cv::Mat>::Failure(
        "cannot be decoded (corrupt, truncated, 0 x 0 pixels or not an image format OpenCV "
        "reads)");
  }
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    return Result<cv::Mat>::Failure("has an unsupported pixel depth (8 or 16 bit expected)");
  }
  if (image.channels() < 1 || image.channels() > 4) {
    return Result<cv::Mat>::Failure("has " + std::to_string(image.channels()) +
                                    " channels (1 to 4 expected)");
  }
  return image;
}

bool ParseMode(const std::string& name, RosMapMode* mode) {
  for (RosMapMode m : {RosMapMode::kTrinary, RosMapMode::kScale, RosMapMode::kRaw}) {
    if (name == RosMapModeName(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

// map_server writes `negate: 0`; nav2 also accepts booleans.
void ReadNegate(const YAML::Node& node, bool* negate, YamlErrors* errors) {
  if (!node.IsDefined() || node.IsNull()) {
    errors->Add("negate", "missing required key");
    return;
  }
  const std::string text = node.IsScalar() ? node.Scalar() : std::string("<non-scalar>");
  try {
    const int v = node.as<int>();
    if (v == 0 || v == 1) {
      *negate = v == 1;
    } else {
      errors->Add("negate", "must be 0 or 1 (or false / true), got " + text);
    }
    return;
  } catch (const YAML::Exception&) {
  }
  try {
    *negate = node.as<bool>();
  } catch (const YAML::Exception&) {
    errors->Add("negate", "wrong type for value '" + text + "' (0 or 1 expected)");
  }
}

bool ReadThreshold(YamlMap* map, const std::string& key, double* value, YamlErrors* errors) {
  if (!map->Required(key, value)) return false;
  if (!(std::isfinite(*value) && *value >= 0.0 && *value <= 1.0)) {
    errors->Add(key, "must be in [0, 1], got " + ShortestDouble(*value));
    return false;
  }
  return true;
}

// yaml-cpp keeps the first of two equal keys without a word; a second one is a mistake.
void ReportDuplicateKeys(const YAML::Node& node, YamlErrors* errors) {
  if (!node.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;  // YamlMap reports non-scalar keys
    if (!seen.insert(kv.first.Scalar()).second) {
      errors->Add("", "duplicate key '" + kv.first.Scalar() + "'");
    }
  }
}

struct ParsedYaml {
  RosMapMetadata meta;
  grid::GridGeometry geometry;  // width and height come from the image
};

Result<ParsedYaml> ParseYaml(const std::string& yaml_path) {
  Result<YAML::Node> doc = LoadYamlFile(yaml_path);
  if (!doc.ok()) return Result<ParsedYaml>::Failure(doc.error());
  YamlErrors errors(yaml_path);
  ParsedYaml parsed;
  RosMapMetadata& meta = parsed.meta;
  ReportDuplicateKeys(*doc, &errors);
  {
    YamlMap map(*doc, "", &errors);  // its destructor reports unknown keys
    if (map.valid()) {
      if (map.Required("image", &meta.image) && meta.image.empty()) {
        errors.Add("image", "must not be empty");
      }
      double resolution = 0.0;
      if (map.Required("resolution", &resolution)) {
        if (std::isfinite(resolution) && resolution > 0.0) {
          parsed.geometry.resolution_m = resolution;
        } else {
          errors.Add("resolution", "must be a positive number of metres per pixel, got " +
                                       ShortestDouble(resolution));
        }
      }
      const YAML::Node origin_node = map.Child("origin");
      std::vector<double> origin;
      if (!origin_node.IsDefined() || origin_node.IsNull()) {
        errors.Add("origin", "missing required key");
      } else if (ReadVector(origin_node, "origin", 3, &origin, &errors)) {
        if (std::isfinite(origin[0]) && std::isfinite(origin[1]) && std::isfinite(origin[2])) {
          parsed.geometry.origin = geometry::Pose2(origin[0], origin[1], origin[2]);
        } else {
          errors.Add("origin", "must be finite [x, y, yaw]");
        }
      }
      ReadNegate(map.Child("negate"), &meta.negate, &errors);
      const bool occupied_ok =
          ReadThreshold(&map, "occupied_thresh", &meta.occupied_thresh, &errors);
      const bool free_ok = ReadThreshold(&map, "free_thresh", &meta.free_thresh, &errors);
      if (occupied_ok && free_ok && meta.free_thresh >= meta.occupied_thresh) {
        errors.Add("free_thresh", "must be below occupied_thresh (" +
                                      ShortestDouble(meta.free_thresh) +
                                      " >= " + ShortestDouble(meta.occupied_thresh) + ")");
      }
      std::string mode_name;
      if (map.Optional("mode", &mode_name) && !ParseMode(mode_name, &meta.mode)) {
        errors.Add("mode", "unknown mode '" + mode_name + "' (trinary, scale or raw)");
      }
      if (map.Optional(kVersionKey, &meta.format_version) &&
          (meta.format_version < 1 || meta.format_version > kRosMapFormatVersion)) {
        errors.Add(kVersionKey, "unsupported version " + std::to_string(meta.format_version) +
                                    " (this build reads 1 to " +
                                    std::to_string(kRosMapFormatVersion) + ")");
      }
    }
  }
  if (!errors.empty()) return Result<ParsedYaml>::Failure(errors.ToString());
  const fs::path image(meta.image);
  meta.image_path =
      image.is_absolute() ? image.string() : (fs::path(yaml_path).parent_path() / image).string();
  return parsed;
}

Result<RosMap> LoadRosMapOrFail(const std::string& yaml_path,
                                const grid::OccupancyGridOptions& grid_options) {
  Result<ParsedYaml> parsed = ParseYaml(yaml_path);
  if (!parsed.ok()) return Result<RosMap>::Failure(parsed.error());
  const RosMapMetadata& meta = parsed->meta;
  Result<cv::Mat> image = ReadImage(meta.image_path);
  if (!image.ok()) {
    return Result<RosMap>::Failure(yaml_path + ": image '" + meta.image_path + "' " +
                                   image.error());
  }
  const PixelRule rule{meta.mode, meta.negate, meta.occupied_thresh, meta.free_thresh};
  const std::vector<int8_t> cells = image->depth() == CV_8U
                                        ? ImageToPercent<uint8_t>(*image, rule)
                                        : ImageToPercent<uint16_t>(*image, rule);
  grid::GridGeometry geometry = parsed->geometry;
  geometry.width = image->cols;
  geometry.height = image->rows;
  return RosMap{grid::FromOccupancyPercent(geometry, cells, grid_options), meta};
}

// A grey level (and transparency) to write for a target percent.
struct Pixel {
  uint8_t grey = 0;
  bool transparent = false;
};

// Finds the pixel whose loaded value has the state `target` has under `grid_options` and is
// nearest to it, trying map_saver's levels first. Unknown is never traded for a value.
Result<Pixel> ChoosePixel(int8_t target, const PixelRule& rule, bool allow_transparent,
                          const grid::OccupancyGridOptions& grid_options) {
  std::vector<Pixel> candidates;
  if (rule.mode == RosMapMode::kRaw) {
    candidates.push_back({static_cast<uint8_t>(target < 0 ? 255 : target), false});
  } else if (target == 100) {
    candidates.push_back({0, false});
  } else if (target == 0) {
    candidates.push_back({254, false});
  } else if (target == grid::kPercentUnknown) {
    candidates.push_back({205, allow_transparent});
  }
  for (int g = 255; g >= 0; --g) candidates.push_back({static_cast<uint8_t>(g), false});
  if (allow_transparent) {
    for (int g = 255; g >= 0; --g) candidates.push_back({static_cast<uint8_t>(g), true});
  }
  const grid::CellState want = grid::PercentState(target, grid_options);
  int best_cost = std::numeric_limits<int>::max();
  Pixel best;
  for (const Pixel& c : candidates) {
    const int8_t loaded = PixelToPercent(c.grey, c.transparent, rule);
    if (grid::PercentState(loaded, grid_options) != want) continue;
    int cost = std::abs(loaded - target);
    if (loaded != target && (loaded < 0 || target < 0)) cost = 1000;
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  }
  if (best_cost == std::numeric_limits<int>::max()) {
    return Result<Pixel>::Failure(
        "no grey level loads with the state of " + std::to_string(target) + " % in " +
        RosMapModeName(rule.mode) + " mode with occupied_thresh " +
        ShortestDouble(rule.occupied_thresh) + ", free_thresh " + ShortestDouble(rule.free_thresh));
  }
  return best;
}

Status SaveRosMapOrFail(const grid::OccupancyGrid& grid, const std::string& yaml_path,
                        const SaveRosMapOptions& options) {
  auto fail = [&yaml_path](const std::string& problem) {
    return Status::Failure(yaml_path + ": " + problem);
  };
  const grid::GridGeometry& geometry = grid.geometry();
  if (geometry.width <= 0 || geometry.height <= 0) {
    return fail("cannot save an empty grid (" + std::to_string(geometry.width) + " x " +
                std::to_string(geometry.height) + " cells)");
  }
  if (!geometry.origin.IsFinite() || !std::isfinite(geometry.resolution_m)) {
    return fail("grid origin and resolution must be finite");
  }
  const double occ = options.occupied_thresh, fre = options.free_thresh;
  if (!(std::isfinite(occ) && std::isfinite(fre) && occ >= 0.0 && occ <= 1.0 && fre >= 0.0 &&
        fre <= 1.0 && fre < occ)) {
    return fail("thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1, got " +
                ShortestDouble(fre) + " and " + ShortestDouble(occ));
  }
  const bool png = options.format == RosMapImageFormat::kPng;
  if (options.mode == RosMapMode::kScale && !png) {
    return fail(
        "scale mode stores unknown cells as transparent pixels, which PGM cannot hold: "
        "use PNG");
  }
  const fs::path image_path = fs::path(yaml_path).replace_extension(png ? ".png" : ".pgm");
  if (image_path == fs::path(yaml_path)) return fail("the YAML path must not end in .pgm/.png");
  const fs::path folder = fs::path(yaml_path).parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec)) {
    return fail("folder '" + folder.string() + "' does not exist");
  }

  // Target value per cell: the state in trinary mode, the (state-preserving) percent else.
  std::vector<int8_t> targets;
  if (options.mode == RosMapMode::kTrinary) {
    targets.resize(static_cast<size_t>(geometry.num_cells()));
    for (int cy = 0; cy < geometry.height; ++cy) {
      for (int cx = 0; cx < geometry.width; ++cx) {
        const grid::CellState s = grid.State(cx, cy);
        targets[geometry.Index(cx, cy)] = s == grid::CellState::kOccupied ? 100
                                          : s == grid::CellState::kFree   ? 0
                                                                          : grid::kPercentUnknown;
      }
    }
  } else {
    targets = grid::ToOccupancyPercent(grid);
  }

  const PixelRule rule{options.mode, false, occ, fre};
  const bool transparency = options.mode == RosMapMode::kScale;
  std::array<std::optional<Pixel>, 102> pixel_of;  // index target + 1
  const int channels = transparency ? 4 : 1;
  cv::Mat image(geometry.height, geometry.width, channels == 4 ? CV_8UC4 : CV_8UC1);
  for (int cy = 0; cy < geometry.height; ++cy) {
    uint8_t* row = image.ptr<uint8_t>(geometry.height - 1 - cy);
    for (int cx = 0; cx < geometry.width; ++cx) {
      const int8_t target = targets[geometry.Index(cx, cy)];
      if (grid::PercentState(target, grid.options()) != grid.State(cx, cy)) {
        return fail("cell (" + std::to_string(cx) + ", " + std::to_string(cy) + ") has a state " +
                    RosMapModeName(options.mode) +
                    " mode cannot store with this grid's thresholds");
      }
      std::optional<Pixel>& pixel = pixel_of[target + 1];
      if (!pixel) {
        Result<Pixel> chosen = ChoosePixel(target, rule, transparency, grid.options());
        if (!chosen.ok()) return fail(chosen.error());
        pixel = *chosen;
      }
      uint8_t* p = row + cx * channels;
      if (channels == 1) {
        p[0] = pixel->grey;
      } else {
        p[0] = p[1] = p[2] = pixel->grey;
        p[3] = pixel->transparent ? 0 : 255;
      }
    }
  }
  std::vector<int> params;
  if (!png) params = {cv::IMWRITE_PXM_BINARY, 1};
  if (!cv::imwrite(image_path.string(), image, params)) {
    return fail("cannot write image '" + image_path.string() + "'");
  }

  // The image name is emitted as a YAML scalar so that odd file names stay one string.
  YAML::Emitter image_name;
  image_name << image_path.filename().string();
  const geometry::Pose2& o = geometry.origin;
  std::ofstream out(yaml_path, std::ios::trunc);
  if (!out) return fail("cannot open for writing");
  out << "# ROS map_server map written by sonarfleet\n"
      << "image: " << image_name.c_str() << "\n"
      << "mode: " << RosMapModeName(options.mode) << "\n"
      << "resolution: " << ShortestDouble(geometry.resolution_m) << "\n"
      << "origin: [" << ShortestDouble(o.x) << ", " << ShortestDouble(o.y) << ", "
      << ShortestDouble(o.theta) << "]\n"
      << "negate: 0\n"
      << "occupied_thresh: " << ShortestDouble(occ) << "\n"
      << "free_thresh: " << ShortestDouble(fre) << "\n"
      << kVersionKey << ": " << kRosMapFormatVersion << "\n";
  out.close();
  if (!out) return fail("write error");
  return OkStatus();
}

}  // namespace

const char* RosMapModeName(RosMapMode mode) {
  switch (mode) {
    case RosMapMode::kTrinary:
      return "trinary";
    case RosMapMode::kScale:
      return "scale";
    case RosMapMode::kRaw:
      return "raw";
  }
  return "?";
}

// The public functions only add a net: yaml-cpp and OpenCV throw, and so can allocation.
Result<RosMap> LoadRosMap(const std::string& yaml_path,
                          const grid::OccupancyGridOptions& grid_options) {
  try {
    return LoadRosMapOrFail(yaml_path, grid_options);
  } catch (const std::exception& e) {
    return Result<RosMap>::Failure(yaml_path + ": " + e.what());
  }
}

Status SaveRosMap(const grid::OccupancyGrid& grid, const std::string& yaml_path,
                  const SaveRosMapOptions& options) {
  try {
    return SaveRosMapOrFail(grid, yaml_path, options);
  } catch (const std::exception& e) {
    return Status::Failure(yaml_path + ": " + e.what());
  }
}

}  // namespace sonarfleet::io
