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
  // An expected echo is marked fragile (Fragile()) when fewer than this many of the cone's
  // rays (one per heading bin) see a surface facing the sensor within
  // robust_echo_tolerance_m (+ _per_m x range) of it: a convex corner such as a desk top's,
  // a post, a wall near the critical angle. Whether the simulator's (or a real) cone hears
  // it depends on centimetres of position and a degree of heading, which a 10 cm, 3-degree
  // table cannot resolve. In the classroom, at the true pose, such readings made the
  // evidence kidnapping detector drift towards "lost" on 58 of 356 half-metre patches
  // (desk aisles); the codes stay the nearest facing range, because the likelihood needs
  // them (expecting what is behind a fragile echo instead raised false confidence before
  // the kidnapping from 4.6 % to 14-25 %). docs/sonar-posts.md. <= 1: nothing is fragile.
  int robust_echo_rays = 3;
  double robust_echo_tolerance_m = 0.1;
  double robust_echo_tolerance_per_m = 0.05;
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
    const size_t i = CodeIndex(x, y, heading_bin);
    return i == kOutside ? kNothing : codes_[i];
  }
  // Whether the expected echo there is fragile (SonarRangeTableOptions::robust_echo_rays);
  // false outside the table and where no echo is expected.
  bool Fragile(float x, float y, int heading_bin) const {
    const size_t i = CodeIndex(x, y, heading_bin);
    if (i == kOutside) return false;
    return (fragile_[i >> 6] >> (i & 63)) & 1u;
  }
  int HeadingBin(double theta_rad) const;
  double CodeToRange(uint8_t code) const { return code * options_.range_step_m; }
  // Table cells (cy * width + cx) where the robot's centre fits: the support of a
  // uniform prior.
  const std::vector<int32_t>& robot_cells() const { return robot_cells_; }
  size_t memory_bytes() const {
    return codes_.size() + fragile_.size() * sizeof(uint64_t) + robot_cells_.size() * sizeof(int32_t);
  }

 private:
  static constexpr size_t kOutside = ~size_t{0};
  size_t CodeIndex(float x, float y, int heading_bin) const {
    const int cx = static_cast<int>((x - origin_x_) * inv_cell_);
    const int cy = static_cast<int>((y - origin_y_) * inv_cell_);
    if (static_cast<unsigned>(cx) >= static_cast<unsigned>(geometry_.width) ||
        static_cast<unsigned>(cy) >= static_cast<unsigned>(geometry_.height) || x < origin_x_ || y < origin_y_)
      return kOutside;
    return (static_cast<size_t>(cy) * geometry_.width + cx) * options_.heading_bins + heading_bin;
  }

  SonarRangeTableOptions options_;
  sensors::SonarModelOptions sonar_;
  grid::GridGeometry geometry_;  // of the table (cell_m), aligned with the map's origin
  float origin_x_ = 0.f, origin_y_ = 0.f, inv_cell_ = 1.f;
  std::vector<uint8_t> codes_;
  std::vector<uint64_t> fragile_;  // one bit per code
  std::vector<int32_t> robot_cells_;
};

}  // namespace sonarfleet::localization
