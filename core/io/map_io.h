#pragma once
// ROS map_server maps: a YAML file (image, resolution, origin, negate, occupied_thresh,
// free_thresh, mode) next to a PGM or PNG image. Loading reproduces the cell values of
// ROS 1 map_server's image_loader.cpp (noetic), so a map reads the same here as on a ROS
// robot; saving writes what map_saver writes and round-trips every cell state.
#include <string>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"

namespace sonarfleet::io {

// Written as `sonarfleet_format_version` next to the map_server keys (which map_server
// ignores); files without it are plain map_server files and load as well.
inline constexpr int kRosMapFormatVersion = 1;

// How image values become occupancy (map_server's `mode`, default trinary).
enum class RosMapMode {
  kTrinary,  // p > occupied_thresh: occupied, p < free_thresh: free, else unknown
  kScale,    // as trinary, but in between is graded and only transparent pixels are unknown
  kRaw,      // the grey value is the percent; values above 100 are unknown
};

// "trinary", "scale", "raw": the YAML spelling.
const char* RosMapModeName(RosMapMode mode);

// What the YAML says besides the geometry, which lives in the grid.
struct RosMapMetadata {
  std::string image;       // as written in the YAML
  std::string image_path;  // `image` resolved against the YAML file's folder
  RosMapMode mode = RosMapMode::kTrinary;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  int format_version = 0;  // 0: the file had no sonarfleet_format_version
};

struct RosMap {
  grid::OccupancyGrid grid;
  RosMapMetadata meta;
};

// Loads a map_server YAML and its image. Each pixel becomes the int8 value map_server
// would publish (p = (255 - v) / 255, or v / 255 with negate; colour averaged; in scale
// mode 1 + 98 * (p - free) / (occupied - free) like image_loader.cpp, not the ROS wiki's
// 99 * ...), then a cell through grid::FromOccupancyPercent() with `grid_options`. Image
// row 0 is the top of the map. On failure the message starts with the YAML path and says
// what is wrong (missing file, syntax, missing / unknown / duplicate key, wrong type or
// value, unreadable image).
Result<RosMap> LoadRosMap(const std::string& yaml_path,
                          const grid::OccupancyGridOptions& grid_options = {});

enum class RosMapImageFormat { kPgm, kPng };

struct SaveRosMapOptions {
  RosMapImageFormat format = RosMapImageFormat::kPgm;
  // kScale needs kPng: unknown cells are transparent pixels.
  RosMapMode mode = RosMapMode::kTrinary;
  double occupied_thresh = 0.65;  // written to the YAML; map_saver's values
  double free_thresh = 0.196;
};

// Writes the image next to the YAML (same stem, .pgm or .png) and the YAML; overwrites.
// Trinary uses map_saver's grey levels (0 occupied, 254 free, 205 unknown); scale and raw
// pick for each cell the grey level whose loaded value is nearest to the cell's percent
// with the same state, so LoadRosMap() with the grid's options gives back every State().
// Fails (nothing thrown) on an empty grid, bad options or a file that cannot be written.
Status SaveRosMap(const grid::OccupancyGrid& grid, const std::string& yaml_path,
                  const SaveRosMapOptions& options = {});

}  // namespace sonarfleet::io
