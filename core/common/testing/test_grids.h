#pragma once
// Small occupancy grids for unit tests.
#include <cstdint>
#include <random>
#include <vector>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::testing_support {

// w x h cells at resolution_m, every cell free (p = 0.01), origin at (0, 0).
inline grid::OccupancyGrid FreeGrid(int w, int h, double resolution_m = 0.05) {
  grid::GridGeometry g;
  g.resolution_m = resolution_m;
  g.width = w;
  g.height = h;
  grid::OccupancyGrid grid(g);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) grid.SetProbability(cx, cy, 0.01);
  return grid;
}

// The same with a border of `wall_cells` occupied cells all around.
inline grid::OccupancyGrid WalledRoom(int w, int h, int wall_cells = 2, double resolution_m = 0.05) {
  grid::OccupancyGrid grid = FreeGrid(w, h, resolution_m);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx)
      if (cx < wall_cells || cy < wall_cells || cx >= w - wall_cells || cy >= h - wall_cells)
        grid.SetProbability(cx, cy, 0.99);
  return grid;
}

// An 80 x 60 walled room with 60 boxes scattered by `seed` (each seed its own map): a map
// that does not compress to almost nothing, for transfer tests that need several chunks.
inline grid::OccupancyGrid BoxedRoom(uint32_t seed, int wall_cells = 2) {
  grid::OccupancyGrid room = WalledRoom(80, 60, wall_cells);
  std::mt19937 rng(seed);
  for (int k = 0; k < 60; ++k) room.SetProbability(8 + rng() % 64, 8 + rng() % 44, 0.99);
  return room;
}

// A 6 x 4 m walled room (120 x 80 cells of 5 cm, walls 10 cm), the same after a half turn
// about (3, 2): every place has a twin. with_box: a 0.5 x 0.5 m box near the corner
// (4.8-5.3, 0.1-0.6) tells the two halves apart.
inline grid::OccupancyGrid TwinRoom(bool with_box) {
  grid::OccupancyGrid g = WalledRoom(120, 80);
  if (with_box)
    for (int cy = 2; cy < 12; ++cy)
      for (int cx = 96; cx < 106; ++cx) g.SetProbability(cx, cy, 0.99);
  return g;
}

// Occupied everywhere but the free axis-aligned rectangles {x0, y0, x1, y1} (metres), a
// w_m x h_m grid of 5 cm cells: rooms and corridors for traffic tests.
struct FreeRect {
  double x0, y0, x1, y1;
};
inline grid::OccupancyGrid RectRooms(double w_m, double h_m, const std::vector<FreeRect>& free) {
  grid::OccupancyGrid g = FreeGrid(static_cast<int>(w_m / 0.05), static_cast<int>(h_m / 0.05));
  for (int cy = 0; cy < g.geometry().height; ++cy)
    for (int cx = 0; cx < g.geometry().width; ++cx) {
      const Eigen::Vector2d p = g.geometry().CellCenter(cx, cy);
      bool f = false;
      for (const FreeRect& r : free) f |= p.x() > r.x0 && p.x() < r.x1 && p.y() > r.y0 && p.y() < r.y1;
      g.SetProbability(cx, cy, f ? 0.01 : 0.99);
    }
  return g;
}

// Two rooms (4 x 2.8 m and 3.9 x 2.8 m) joined by a 2 m long, 0.7 m wide corridor (one
// robot wide) along y = 1.5, in a 10 x 3 m grid.
inline grid::OccupancyGrid TwoRoomsAndACorridor() {
  return RectRooms(10, 3, {{0.1, 0.1, 4, 2.9}, {4, 1.15, 6, 1.85}, {6, 0.1, 9.9, 2.9}});
}

// An L-shaped 8 x 6 m room with a pillar (no symmetry), 5 cm cells: for localization tests.
inline grid::OccupancyGrid LRoom() {
  grid::GridGeometry g;
  g.resolution_m = 0.05;
  g.width = 160;
  g.height = 120;
  grid::OccupancyGrid map(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const bool outer = cx < 2 || cy < 2 || cx >= g.width - 2 || cy >= g.height - 2;
      const bool notch = cx >= 100 && cy >= 70;  // the L's missing corner
      const bool pillar = cx >= 40 && cx < 46 && cy >= 40 && cy < 46;
      map.SetProbability(cx, cy, outer || notch || pillar ? 0.99 : 0.01);
    }
  return map;
}

}  // namespace sonarfleet::testing_support
