#pragma once
// A side-by-side picture of maps of the same place (seed 000 Fig. 4: the laser map next
// to the sonar map), e.g. sonar map | laser map | ground truth, each with a caption.
// Returns the image; the caller writes it (cv::imwrite).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::mapping {

struct MapPanel {
  const grid::OccupancyGrid* map = nullptr;
  std::string caption;  // e.g. "sonar (F1 0.87)"
};

struct MapFigureOptions {
  int panel_width_px = 800;                 // each map is scaled to about this width
  int caption_height_px = 36;
  int gap_px = 8;
  std::vector<Eigen::Vector2d> trajectory;  // drawn on every panel when given (map frame)
};

// Grey levels show the probability of occupancy (black = occupied, white = free), so the
// cone model's soft evidence stays visible; unknown cells (log-odds 0) are a light
// blue-grey. Panels of different sizes are top-aligned.
cv::Mat RenderMapPanels(const std::vector<MapPanel>& panels, const MapFigureOptions& options = {});

// Where the occupied cells of `map` agree with `reference` (within `tolerance_cells`):
// green = found, red = in the map only (false positive), blue = in the (masked)
// reference only (missed); free cells white, the rest light grey. Same geometry
// (asserted); mask as for CompareMaps(), may be null. One pixel per cell, map row 0 at
// the bottom like the other panels.
cv::Mat RenderOccupiedErrors(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference,
                             const std::vector<uint8_t>* mask, int tolerance_cells = 1);

}  // namespace sonarfleet::mapping
