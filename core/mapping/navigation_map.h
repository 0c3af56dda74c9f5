#pragma once
// The map the fleet navigates on, finished from the rig's two maps of the same drive
// (seed 002: sonar and laser integrated, each for what it sees well). The laser map gives
// the walls and the free space exactly; the sonar map adds what the laser cannot see
// (table tops above the laser's plane, glass), nothing else:
// - a sonar obstacle near a laser obstacle is the laser's (the laser places it exactly);
// - no obstacle where the rig's own body passed (its footprint swept the cells free at
//   every height): echo arcs smeared across an aisle the rig drove through go;
// - a table is a top the sonar hears over legs the laser sees: two small laser blobs are
//   legs of one top when the sonar heard an obstacle along enough of the line between them
//   and the rig never crossed that line; the convex hull of each group of joined legs is
//   occupied as the top's outline, so the map has no gap in a top the sonar heard only
//   from some sides, and the phantom arcs around it go;
// - other sonar-only obstacles (glass, furniture without legs) stay as heard, except stray
//   clusters of a few cells that do not close an opening in a laser wall.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"
#include "core/mapping/sonar_mapper.h"

namespace sonarfleet::mapping {

struct NavigationMapOptions {
  int laser_explains_cells = 2;     // a sonar obstacle within this many cells of a laser one is the laser's
  double swept_radius_m = 0.15;     // the rig's footprint radius (robot model radius_m)
  int max_leg_cells = 12;            // a laser blob of at most this many cells may be a table leg
  // A table's legs: the sides of their rectangle between these, corners within this cosine
  // of square, the fourth leg within leg_snap_m of where the other three put it.
  double min_table_side_m = 0.3;
  double max_table_side_m = 1.7;
  double max_corner_cos = 0.1;
  double leg_snap_m = 0.1;
  // A top may stand on three legs the laser saw (the fourth hidden or cleared by the free
  // rays passing it); those are chosen after the tops on four.
  bool allow_missing_leg = true;
  // At least this fraction of a top's outline within two cells of a sonar obstacle: the
  // sonar heard a top there.
  double min_heard_fraction = 0.1;
  int cluster_join_cells = 3;        // sonar-only cells this near (Chebyshev) are one cluster
  // Smaller sonar-only clusters are dropped: stray echoes, such as the short arcs that late
  // echoes in a room's corner leave (0.3-0.5 m). Glass panes are longer. At 6 such arcs near
  // the classroom's north wall kept a robot starting in the north-west corner "localized" at
  // the mirror place for 12 % of its updates (docs/exploring.md); at 12, none.
  int min_cluster_cells = 12;
  // A smaller cluster is kept when most of its cells lie in an opening of a laser wall:
  // along a row or a column, walls on both sides no more than max_opening_m apart, each
  // running on in line for at least opening_wall_m beyond the opening (a wall's end, not a
  // wall across the scan: a corridor's two walls are not an opening). That is glass across
  // a doorway, which the sonar hears only from in front: the classroom's closed 1 m glass
  // door came out as 9 cells, was dropped, and the fleet planned through it and jammed
  // there (scripts/eval demo). The doorways the rig drove through are swept clear first.
  // 0: off.
  double max_opening_m = 2.5;
  double opening_wall_m = 0.5;
};

struct NavigationMapStats {
  int64_t laser_occupied = 0;       // cells occupied from the laser map
  int64_t sonar_only = 0;           // sonar obstacles the laser does not explain, kept
  int64_t sonar_explained = 0;      // sonar obstacles left to the laser
  int64_t sonar_swept = 0;          // sonar obstacles where the rig's body passed
  int64_t sonar_dropped = 0;        // in clusters too small to keep
  int64_t sonar_in_openings = 0;    // in small clusters kept: glass across a wall's opening
  int64_t sonar_on_tables = 0;      // at a table top (replaced by its outline)
  int tables = 0;                   // table tops closed over four legs
};

struct NavigationMap {
  grid::OccupancyGrid map;
  NavigationMapStats stats;
};

// The sonar mapper's options for the sonar map FinishNavigationMap takes its sonar-only
// obstacles from: echo arcs +- 3 cm thick, each cell on its own arc support. The sonar
// map's defaults (+- 4 cm, support +- 1 cell) find more of the walls a sonar sees, which
// the laser gives here, and leave more phantom cells, which the laser cannot take out
// (classroom rig map, seed 1: navigation map precision 1.000 with these, 0.971 with the
// defaults).
SonarMapperOptions NavigationSonarMapperOptions();

// `sonar` and `laser` must have the same geometry (else an error saying so); `path` is the
// rig's trajectory in the map frame (positions, any spacing: the footprint is swept
// between consecutive ones). The result has the sonar map's geometry and options; its
// cells are saturated (log_odds_max occupied, log_odds_min free, 0 unknown).
Result<NavigationMap> FinishNavigationMap(const grid::OccupancyGrid& sonar, const grid::OccupancyGrid& laser,
                                          const std::vector<Eigen::Vector2d>& path,
                                          const NavigationMapOptions& options = {});

}  // namespace sonarfleet::mapping
