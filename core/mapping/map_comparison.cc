#include "core/mapping/map_comparison.h"

#include <algorithm>
#include <cmath>

#include "core/grid/ray_trace.h"
#include "core/grid/wall_normal.h"

namespace sonarfleet::mapping {

namespace {

// Occupied cells of `grid` dilated by `k` cells (Chebyshev): a separable max filter.
std::vector<uint8_t> DilatedOccupied(const grid::OccupancyGrid& grid, int k) {
  const int w = grid.width(), h = grid.height();
  std::vector<uint8_t> occ(static_cast<size_t>(w) * h, 0), rows(occ.size(), 0), out(occ.size(), 0);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) occ[cy * w + cx] = grid.IsOccupied(cx, cy);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      uint8_t v = 0;
      for (int dx = std::max(0, cx - k); dx <= std::min(w - 1, cx + k) && !v; ++dx) v = occ[cy * w + dx];
      rows[cy * w + cx] = v;
    }
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      uint8_t v = 0;
      for (int dy = std::max(0, cy - k); dy <= std::min(h - 1, cy + k) && !v; ++dy) v = rows[dy * w + cx];
      out[cy * w + cx] = v;
    }
  return out;
}

double Ratio(int64_t a, int64_t b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }

}  // namespace

std::vector<uint8_t> VisibleMask(const grid::OccupancyGrid& reference, const std::vector<Eigen::Vector2d>& positions,
                                 double max_range_m, double max_incidence_rad, int num_rays) {
  const grid::GridGeometry& g = reference.geometry();
  std::vector<uint8_t> mask(static_cast<size_t>(g.num_cells()), 0);
  const double cos_max = std::cos(std::min(max_incidence_rad, M_PI / 2));
  auto is_wall = [&](int x, int y) { return reference.IsOccupied(x, y); };
  for (const Eigen::Vector2d& p : positions) {
    for (int k = 0; k < num_rays; ++k) {
      const double a = 2.0 * M_PI * k / num_rays;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      grid::TraceCells(g, p, p + max_range_m * dir, [&](int cx, int cy) {
        if (!g.Contains(cx, cy)) return false;
        if (reference.IsFree(cx, cy)) {
          mask[g.Index(cx, cy)] = 1;
          return true;
        }
        if (cos_max > 0.0) {
          const auto normal = grid::LocalWallNormal(is_wall, cx, cy, 2);
          if (normal && std::abs(dir.dot(*normal)) < cos_max) return false;
        }
        mask[g.Index(cx, cy)] = 1;
        return false;
      });
    }
  }
  return mask;
}

Result<MapComparison> CompareMaps(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference,
                                  const std::vector<uint8_t>* mask, const MapComparisonOptions& options) {
  if (!(map.geometry() == reference.geometry()))
    return Result<MapComparison>::Failure("map comparison: the map (" + std::to_string(map.width()) + " x " +
                                          std::to_string(map.height()) + " cells) and the reference (" +
                                          std::to_string(reference.width()) + " x " +
                                          std::to_string(reference.height()) +
                                          ") do not have the same geometry (size, resolution, origin)");
  const grid::GridGeometry& g = map.geometry();
  if (mask && mask->size() != static_cast<size_t>(g.num_cells()))
    return Result<MapComparison>::Failure("map comparison: the mask has " + std::to_string(mask->size()) +
                                          " cells, the maps " + std::to_string(g.num_cells()));
  const int k = std::max(0, options.tolerance_cells);
  const std::vector<uint8_t> map_near = DilatedOccupied(map, k), ref_near = DilatedOccupied(reference, k);
  MapComparison c;
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const int i = g.Index(cx, cy);
      const bool seen = !mask || (*mask)[i];
      const grid::CellState m = map.State(cx, cy), r = reference.State(cx, cy);
      if (m == grid::CellState::kOccupied) {
        ++c.map_occupied;
        c.map_occupied_true += ref_near[i];
      }
      if (r == grid::CellState::kOccupied && seen) {
        ++c.reference_occupied;
        c.reference_occupied_found += map_near[i];
      }
      const bool m_free = m == grid::CellState::kFree, r_free = r == grid::CellState::kFree;
      c.map_free += m_free;
      c.reference_free += r_free && seen;
      c.free_both += m_free && r_free;
    }
  }
  c.precision = Ratio(c.map_occupied_true, c.map_occupied);
  c.recall = Ratio(c.reference_occupied_found, c.reference_occupied);
  c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
  c.free_precision = Ratio(c.free_both, c.map_free);
  // Seen free reference cells the map has free; free_both may include unseen ones.
  int64_t seen_free_both = 0;
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
      seen_free_both += map.IsFree(cx, cy) && reference.IsFree(cx, cy) && (!mask || (*mask)[g.Index(cx, cy)]);
  c.free_recall = Ratio(seen_free_both, c.reference_free);
  // |A or B| = |A| + |B| - |A and B| with A = map free, B = seen reference free.
  c.free_agreement = Ratio(c.free_both, c.map_free + c.reference_free - seen_free_both);
  return c;
}

}  // namespace sonarfleet::mapping
