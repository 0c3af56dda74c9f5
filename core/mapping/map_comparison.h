#pragma once
// How well a built occupancy map matches a reference (a world's ground truth): occupied
// cells as precision / recall / F1 with a tolerance of one cell, and free space. Only what
// a range sensor could have seen from the trajectory counts against recall: the inside of
// thick walls and rooms never entered are not the map's fault.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"

namespace sonarfleet::mapping {

struct MapComparisonOptions {
  int tolerance_cells = 1;  // an occupied cell matches if the other map has one this near (Chebyshev)
};

struct MapComparison {
  int64_t map_occupied = 0;        // occupied cells of the map
  int64_t map_occupied_true = 0;   // ...with a reference occupied cell within tolerance
  int64_t reference_occupied = 0;  // occupied reference cells inside the mask
  int64_t reference_occupied_found = 0;  // ...with a map occupied cell within tolerance
  double precision = 0.0, recall = 0.0, f1 = 0.0;
  int64_t map_free = 0, reference_free = 0;  // reference: inside the mask
  int64_t free_both = 0;                     // free in the map and in the reference
  double free_precision = 0.0;  // free map cells that are free in the reference
  double free_recall = 0.0;     // seen free reference cells that the map has free
  // Jaccard index of the free space: |map free AND reference free| /
  // |map free OR seen reference free|; 1 = the same free space.
  double free_agreement = 0.0;
};

// Cells of `reference` a range sensor sees from `positions` (map frame) within
// max_range_m: rays in every direction cross free cells and stop at the first cell that
// is not free, which is marked too if the ray meets its wall within max_incidence_rad of
// the wall's normal (a sonar hears no direct echo beyond its critical angle; pi/2: any
// ray; corners and blobs count as facing every way). One byte per cell, row-major like
// the grid.
std::vector<uint8_t> VisibleMask(const grid::OccupancyGrid& reference, const std::vector<Eigen::Vector2d>& positions,
                                 double max_range_m, double max_incidence_rad = M_PI / 2, int num_rays = 720);

// Compares `map` with `reference` (same geometry, else an error saying so). `mask`
// (optional, from VisibleMask) restricts the reference cells that recall counts.
Result<MapComparison> CompareMaps(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference,
                                  const std::vector<uint8_t>* mask = nullptr,
                                  const MapComparisonOptions& options = {});

}  // namespace sonarfleet::mapping
