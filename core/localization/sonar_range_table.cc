#include "core/localization/sonar_range_table.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <thread>

#include "core/sensors/range_scene.h"

namespace sonarfleet::localization {

namespace {

grid::DistanceField WallDistance(const grid::OccupancyGrid& map) {
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  return grid::DistanceField(map, df);
}

}  // namespace

int SonarRangeTable::HeadingBin(double theta) const {
  const int n = options_.heading_bins;
  int b = static_cast<int>(std::floor(theta / (2.0 * M_PI) * n + 0.5)) % n;
  return b < 0 ? b + n : b;
}

SonarRangeTable::SonarRangeTable(const grid::OccupancyGrid& map, const sensors::SonarModelOptions& sonar,
                                 const SonarRangeTableOptions& options)
    : options_(options), sonar_(sonar) {
  assert(map.geometry().origin.theta == 0.0 && "rotated map origins are not supported");
  const grid::GridGeometry& mg = map.geometry();
  geometry_.resolution_m = options_.cell_m;
  geometry_.origin = mg.origin;
  geometry_.width = static_cast<int>(std::ceil(mg.width_m() / options_.cell_m));
  geometry_.height = static_cast<int>(std::ceil(mg.height_m() / options_.cell_m));
  origin_x_ = static_cast<float>(mg.origin.x);
  origin_y_ = static_cast<float>(mg.origin.y);
  inv_cell_ = static_cast<float>(1.0 / options_.cell_m);
  const int bins = options_.heading_bins;
  codes_.assign(static_cast<size_t>(geometry_.num_cells()) * bins, kNothing);
  fragile_.assign((codes_.size() + 63) / 64, 0);

  const grid::DistanceField walls = WallDistance(map);
  for (int cy = 0; cy < geometry_.height; ++cy)
    for (int cx = 0; cx < geometry_.width; ++cx)
      // The field is measured between cell centres; walls are half a map cell nearer.
      if (walls.At(geometry_.CellCenter(cx, cy)) - 0.5 * mg.resolution_m >= options_.robot_radius_m)
        robot_cells_.push_back(cy * geometry_.width + cx);
  const sensors::RangeScene scene(walls, {});
  const double bin_rad = 2.0 * M_PI / bins;
  const int half = static_cast<int>(std::floor(sonar_.half_angle_rad / bin_rad + 1e-9));
  const double cos_critical = std::cos(sonar_.critical_angle_rad);
  const double max_range = sonar_.max_range_m;
  const int robust_rays = options_.robust_echo_rays;
  const float tolerance = static_cast<float>(options_.robust_echo_tolerance_m);
  const float tolerance_per_m = static_cast<float>(options_.robust_echo_tolerance_per_m);

  auto build_rows = [&](int row_begin, int row_end) {
    std::vector<float> ray_range(bins);
    std::vector<uint8_t> ray_facing(bins);
    std::vector<float> facing(2 * half + 1);
    for (int cy = row_begin; cy < row_end; ++cy) {
      for (int cx = 0; cx < geometry_.width; ++cx) {
        const Eigen::Vector2d p = geometry_.CellCenter(cx, cy);
        // Only where a sensor can be: free space. Anything else keeps kNothing.
        if (map.StateAt(p) != grid::CellState::kFree) continue;
        for (int b = 0; b < bins; ++b) {
          const double a = b * bin_rad;
          const sensors::RayHit h = scene.Cast(p, a, max_range, sensors::SensorKind::kSonar);
          ray_range[b] = h.hit ? static_cast<float>(h.range_m) : -1.f;
          ray_facing[b] = h.hit && -h.normal.dot(Eigen::Vector2d(std::cos(a), std::sin(a))) >= cos_critical;
        }
        uint8_t* out = &codes_[(static_cast<size_t>(cy) * geometry_.width + cx) * bins];
        for (int b = 0; b < bins; ++b) {
          float direct = 1e9f;
          bool any = false;
          int num_facing = 0;
          for (int k = -half; k <= half; ++k) {
            const int r = (b + k + bins) % bins;
            if (ray_range[r] < 0.f) continue;
            any = true;
            if (ray_facing[r]) facing[num_facing++] = ray_range[r];
          }
          for (int i = 0; i < num_facing; ++i) direct = std::min(direct, facing[i]);
          if (num_facing > 0 && robust_rays > 1) {
            int confirming = 0;
            for (int i = 0; i < num_facing; ++i)
              confirming += facing[i] <= direct * (1.f + tolerance_per_m) + tolerance;
            if (confirming < robust_rays) {
              // Rows are split between threads at word boundaries (below), so no two write one word.
              const size_t bit = (static_cast<size_t>(cy) * geometry_.width + cx) * bins + b;
              fragile_[bit >> 6] |= uint64_t{1} << (bit & 63);
            }
          }
          if (direct < 1e8f) {
            const int code = static_cast<int>(std::lround(direct / options_.range_step_m));
            out[b] = static_cast<uint8_t>(std::min(code, static_cast<int>(kMaxRangeCode)));
          } else {
            out[b] = any ? kGrazingOnly : kNothing;
          }
        }
      }
    }
  };
  const int threads = std::max(1, options_.threads);
  std::vector<std::thread> pool;
  // A multiple of 64 rows: every thread's first fragile bit starts a word.
  const int rows_per = ((geometry_.height + threads - 1) / threads + 63) / 64 * 64;
  for (int t = 0; t < threads; ++t) {
    const int begin = t * rows_per, end = std::min(geometry_.height, begin + rows_per);
    if (begin < end) pool.emplace_back(build_rows, begin, end);
  }
  for (auto& th : pool) th.join();
}

}  // namespace sonarfleet::localization
