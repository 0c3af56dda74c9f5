#pragma once
// A picture of one localization run: the map, the true and the estimated trajectory
// (estimated only where the filter said it was localized, so wrong confidence shows),
// and particle clouds at chosen moments.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/grid/occupancy_grid.h"
#include "core/localization/sonar_mcl.h"

namespace sonarfleet::viz {

struct LocalizationFrame {
  geometry::Pose2 truth, estimate;
  bool localized = false;
};

struct LocalizationRenderInput {
  const grid::OccupancyGrid* map = nullptr;
  std::vector<LocalizationFrame> frames;  // in time order
  std::vector<std::pair<std::string, std::vector<localization::Particle>>> clouds;  // label, particles
  std::string title;
};

cv::Mat RenderLocalization(const LocalizationRenderInput& input, int target_width_px = 1400);

}  // namespace sonarfleet::viz
