#pragma once
// Between the 2D occupancy grid and OctoMap's 3D OcTree (Hornung et al. 2013), and the
// OcTree's binary .bt files. A 2D cell stands for a vertical band of voxels; OctoMap's
// voxel lattice is fixed (voxel edges at multiples of its resolution), so a grid whose cells
// do not sit on that lattice is resampled at voxel-column centres.
#include <octomap/OcTree.h>

#include <memory>
#include <string>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"

namespace sonarfleet::io {

// The heights (m, map frame) a 2D cell stands for. A voxel belongs to the band when its
// centre z is in [z_min_m, z_max_m), so adjacent bands share no voxel.
struct HeightBand {
  double z_min_m = 0.0;
  double z_max_m = 2.0;  // floor to above head height: what a ground robot can meet
};

// Each voxel column whose centre lies in a grid cell takes that cell's state over the band:
// occupied cells become occupied voxels (at the tree's upper clamp), free cells free voxels
// (lower clamp), unknown cells stay absent. The tree is pruned. Requires
// octree_resolution_m > 0 and z_min_m < z_max_m (asserted); cells beyond OctoMap's
// +-32768-voxel range are dropped.
octomap::OcTree GridToOcTree(const grid::OccupancyGrid& grid, const HeightBand& band,
                             double octree_resolution_m);

// A cell is occupied if any voxel in the band over it is occupied, free if at least one is
// known and all known ones are free, else unknown. "Over it" means voxel columns whose
// centre lies in the cell, or, when the voxels are coarser than the cells and no centre
// does, the column under the cell's centre. States become the grid's clamps (occupied:
// log_odds_max, free: log_odds_min, unknown: 0).
grid::OccupancyGrid OcTreeToGrid(const octomap::OcTree& tree, const HeightBand& band,
                                 const grid::GridGeometry& geometry,
                                 const grid::OccupancyGridOptions& options = {});

// As above, on a grid at the tree's resolution covering the x-y bounding box of all the
// tree's known voxels (any height); an empty tree gives a 0 x 0 grid.
grid::OccupancyGrid OcTreeToGrid(const octomap::OcTree& tree, const HeightBand& band,
                                 const grid::OccupancyGridOptions& options = {});

// Writes the tree as an OctoMap binary file (.bt: occupied / free per leaf, readable by
// octovis and octomap_server). The header's resolution is written with full precision
// (OctoMap's own writer keeps 6 digits). Fails if the file cannot be written.
Status WriteBt(const octomap::OcTree& tree, const std::string& path);

// Reads a .bt file. The node stream is checked before OctoMap parses it: OctoMap only
// compares node counts afterwards, having read uninitialised bytes past the end of a
// truncated stream and followed inner nodes below the tree's 16 levels (it accepted one of
// 194 truncations of a test file). A missing, truncated, corrupt or non-OcTree file gives
// a message naming the file.
// Corruption that keeps the structure valid (a flipped free/occupied bit) cannot be seen:
// the format has no checksum.
Result<std::unique_ptr<octomap::OcTree>> ReadBt(const std::string& path);

}  // namespace sonarfleet::io
