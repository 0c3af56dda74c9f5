#pragma once
// Precomputed sonar cone ranges for Monte Carlo localization (seed 000, V-B: "precompute
// what can be precomputed"). For every cell of a coarse grid over the map and every
// heading bin, the range a sonar at that cell, pointing that way, should measure under
// the cone model: the nearest surface inside the cone that faces the sensor within the
// critical angle (core/sensors/sonar_model.h). A particle's expected readings are then
// table lookups instead of ray casts.
#include <cstdint>
#include <vector>

#include "core/grid/occupancy_grid.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::localization {

struct SonarRangeTableOptions {
  double cell_m = 0.1;         // table resolution (coarser than the map is fine: ~cone width)
  int heading_bins = 120;      // 3 deg: the simulator's ray spacing for an 11-ray 15 deg cone
  double range_step_m = 0.02;  // quantization of the stored ranges
  int threads = 2;             // building is parallel over rows
  double robot_radius_m = 0.17;  // cells where the robot's centre fits are listed for sampling
};

class SonarRangeTable {
 public:
  // Codes stored per (cell, heading): 0..kMaxRangeCode = range / range_step_m, or:
  static constexpr uint8_t kGrazingOnly = 254;  // surfaces in the cone, none facing it: silence or a late echo
  static constexpr uint8_t kNothing = 255;      // nothing within max range (or cell not free)
  static constexpr uint8_t kMaxRangeCode = 250;

  // Builds the table for `map` as a sonar with `sonar` options would see it. Unknown
  // map cells count as obstacles (outside the known map nothing can be trusted).
  SonarRangeTable(const grid::OccupancyGrid& map, const sensors::SonarModelOptions& sonar,
                  const SonarRangeTableOptions& options = {});

  const SonarRangeTableOptions& options() const { return options_; }
  const grid::GridGeometry& geometry() const { return geometry_; }
  const sensors::SonarModelOptions& sonar() const { return sonar_; }
  int heading_bins() const { return options_.heading_bins; }

  // Code for a sensor at map point (x, y) with heading bin h; kNothing outside the table.
  uint8_t Lookup(float x, float y, int heading_bin) const {
    const int cx = static_cast<int>((x - origin_x_) * inv_cell_);
    const int cy = static_cast<int>((y - origin_y_) * inv_cell_);
    if (static_cast<unsigned>(cx) >= static_cast<unsigned>(geometry_.width) ||
        static_cast<unsigned>(cy) >= static_cast<unsigned>(geometry_.height) || x < origin_x_ || y < origin_y_)
      return kNothing;
    return codes_[(static_cast<size_t>(cy) * geometry_.width + cx) * options_.heading_bins + heading_bin];
  }
  int HeadingBin(double theta_rad) const;
  double CodeToRange(uint8_t code) const { return code * options_.range_step_m; }
  // Table cells (cy * width + cx) where the robot's centre fits: the support of a
  // uniform prior.
  const std::vector<int32_t>& robot_cells() const { return robot_cells_; }
  size_t memory_bytes() const { return codes_.size() + robot_cells_.size() * sizeof(int32_t); }

 private:
  SonarRangeTableOptions options_;
  sensors::SonarModelOptions sonar_;
  grid::GridGeometry geometry_;  // of the table (cell_m), aligned with the map's origin
  float origin_x_ = 0.f, origin_y_ = 0.f, inv_cell_ = 1.f;
  std::vector<uint8_t> codes_;
  std::vector<int32_t> robot_cells_;
};

}  // namespace sonarfleet::localization
