#pragma once
// Occupancy mapping with sonars from known poses: the cone inverse sensor model of
// Moravec & Elfes 1985 in log-odds, as seed 000 (V-A) builds its sonar map along a laser
// SLAM trajectory. It addresses the open complaints about ROS's sonar costmap layer:
// - a reading without an echo clears free space (up to a clearing range) and never paints
//   an obstacle at maximum range;
// - obstacles that go away are cleared: log-odds saturate (Yguel et al. 2007), so new
//   evidence flips a cell in a bounded number of readings;
// - specular reflection (a wall hit at grazing incidence sends the pulse away: no echo or a
//   late, too long one) does not erase walls: an occupied cell whose surface the beam
//   meets beyond the sonar's critical angle gets no free evidence from that reading; the
//   cone stops at known walls (nothing behind them is cleared, no late multi-path echo is
//   painted behind them); an echo arc puts little evidence on cells already known free.
//   This is the "conflict" reasoning of Konolige's MURIEL (1997) reduced to what the cone
//   model needs.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "core/grid/occupancy_grid.h"
#include "core/mapping/trajectory.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::mapping {

struct SonarMapperOptions {
  // Log-odds added on the cone's axis (Moravec & Elfes 1985); off the axis they fall as
  // 1 - (phi / half_angle)^2 across the cone.
  double occupied_log_odds = 0.5;   // on the echo arc
  double free_log_odds = -0.4;      // inside the cone, near the sensor
  // Free evidence falls with distance from 1 at the sensor to this at the echo (Elfes:
  // the nearer part of the cone is the surer one).
  double free_range_weight_at_echo = 0.8;
  // The echo arc covers range +- this. 4 cm on 5 cm cells: at 3 cm the arc met an oblique
  // wall in too few cells (office, true poses: recall 0.77, 0.86 at 4 cm; precision 0.84 -> 0.79).
  double arc_half_thickness_m = 0.04;
  // Echoes farther than this clear the cone up to the echo but paint no arc: the arc is
  // 2 r tan(half-angle) wide, so a far echo says little about where the obstacle is, and
  // walls far away are seen again from nearer as the robot moves.
  double max_occupied_range_m = 3.0;
  // A reading without an echo: free space up to this range, weaker evidence (a dropout
  // looks the same), never an obstacle.
  double no_echo_clearing_range_m = 2.0;
  double no_echo_weight = 0.5;
  // Saturation: a cell never gets surer than this, so a moved obstacle is cleared (and a
  // new one appears) after a bounded number of readings.
  float log_odds_min = -2.0f;
  float log_odds_max = 3.5f;
  // Specular echoes. A cell counts as a known wall for these tests above this log-odds.
  bool protect_grazing_walls = true;
  bool skip_occluded_arcs = true;
  double structure_log_odds = 1.5;
  // Incidence beyond the sonar's critical angle (from the robot model) minus this margin
  // counts as grazing.
  double critical_angle_margin_rad = 0.0;
  int normal_window_cells = 2;  // wall orientation from occupied cells within +- this
  // An echo arc cell the map already knows to be free gets this fraction of the occupied
  // evidence: the echo more likely came from the arc's unknown or occupied part.
  double arc_weight_on_free = 0.2;
  // With an arc support (SetArcSupport), an echo puts its occupied evidence only on the
  // arc cells whose support is at least this fraction of the best-supported cell on its
  // arc: the echo came from ONE place on the arc, most likely where other echoes' arcs
  // cross (the arc-intersection idea of Moravec & Elfes 1985 and Choset's arc carving);
  // the rest of the arc, across an aisle, gets nothing from it.
  double arc_support_fraction = 0.5;
  // A cell's support is the best within +- this many cells of it (0: its own): an arc
  // +- 4 cm thick on 5 cm cells covers one or two cells of a wall by turns, and the votes
  // along a wall alternate with it, so a wall came out dashed. With 1 (office, true poses,
  // 3 passes: F1 0.807 -> 0.830, recall 0.74 -> 0.80) the price is a post's carved arc
  // keeping a cell more on each side (SonarMapperTest.ArcSupportPutsEachEchoWhereTheArcsCross).
  int arc_support_window_cells = 1;
};

struct SonarMapperStats {
  int64_t readings = 0;          // given to the mapper
  int64_t echoes = 0;            // integrated with an echo
  int64_t no_echo = 0;           // integrated as free space only
  int64_t too_close = 0;         // ignored (nothing known but "something is near")
  int64_t no_pose = 0;           // no trajectory pose at the firing time
  int64_t unknown_sonar = 0;     // index not in the robot model
  int64_t invalid = 0;           // NaN / negative range, bad status
  int64_t cells_protected = 0;   // free updates withheld from grazing walls
  int64_t rays_stopped = 0;      // cone rays that ended at a known wall before the echo
  int64_t arc_cells_dropped = 0; // echo arc cells left out for lack of support
};

class SonarMapper {
 public:
  // `model` gives the sonar cone (half-angle, ranges, critical angle) and the mounts
  // (sonar extrinsics; the calibrated model once calibration has run).
  SonarMapper(const grid::GridGeometry& geometry, const robot::RobotModel& model, const SonarMapperOptions& options);

  // The map the specular tests look at: by default the map being built. A map from an
  // earlier pass over the same data gives the tests the final walls from the first
  // reading on (two-pass offline mapping). Must have the same geometry (asserted).
  void SetStructureMap(std::shared_ptr<const grid::OccupancyGrid> structure);

  // Per-cell support for placing echoes on their arcs (see arc_support_fraction), one
  // float per cell in row-major order: arc_votes() of an earlier pass over the same data.
  // Size must match the geometry (asserted). Taken over arc_support_window_cells here.
  void SetArcSupport(std::shared_ptr<const std::vector<float>> support);

  // One reading of a sonar at `sensor_in_map` (x along the cone's axis).
  void IntegrateReading(const geometry::Pose2& sensor_in_map, double range_m, sensors::SonarStatus status);
  // A scan with the robot at a known pose.
  void Integrate(const sensors::SonarScan& scan, const geometry::Pose2& robot_in_map);
  // A scan along a trajectory: each reading at the robot's pose at its firing time.
  void Integrate(const sensors::SonarScan& scan, const Trajectory& trajectory);

  const grid::OccupancyGrid& map() const { return map_; }
  const SonarMapperStats& stats() const { return stats_; }
  const SonarMapperOptions& options() const { return options_; }
  // Unsaturated arc votes: every painted echo arc adds w / sum(w) to each of its cells (w
  // the cone's angular weight), so one echo is worth 1 in total, spread over its arc, and
  // cells where many arcs cross collect the most.
  const std::vector<float>& arc_votes() const { return votes_; }

 private:
  void IntegrateMounted(const sensors::SonarMeasurement& m, const geometry::Pose2& robot_in_map);
  bool IsWall(int cx, int cy) const;
  // True when the beam from `sensor` (grid coordinates) meets the wall at cell (cx, cy)
  // beyond the critical angle, so the sonar could not have heard it.
  bool IsGrazing(const Eigen::Vector2d& sensor, int cx, int cy) const;
  grid::GridGeometry UnitGeometry() const;
  // Adds the current echo's arc (arc_) to the votes and, where supported, to the map.
  void PaintArc();

  robot::RobotModel model_;
  SonarMapperOptions options_;
  grid::OccupancyGrid map_;
  std::shared_ptr<const grid::OccupancyGrid> structure_;
  std::shared_ptr<const std::vector<float>> support_;
  std::vector<float> votes_;
  struct ArcCell {
    int index;
    float log_odds;  // occupied evidence for this cell from the current echo
    float weight;    // cone weight, for the votes
  };
  std::vector<ArcCell> arc_;  // the current echo's arc cells
  SonarMapperStats stats_;
  double cos_critical_ = 0.0;
  std::vector<uint32_t> stamp_;  // reading that last updated each cell
  uint32_t reading_id_ = 0;
};

// Offline: integrates `scans` along `trajectory` `passes` times; each later pass starts from
// an empty map and uses the previous pass's map as its structure map and the previous pass's
// arc votes as its arc support. `progress`, when given, gets the fraction done (0-1) now and
// then, and 1 at the end.
std::unique_ptr<SonarMapper> BuildSonarMap(const grid::GridGeometry& geometry, const robot::RobotModel& model,
                                           const SonarMapperOptions& options,
                                           const std::vector<sensors::SonarScan>& scans,
                                           const Trajectory& trajectory, int passes = 1,
                                           const std::function<void(double)>& progress = {});

}  // namespace sonarfleet::mapping
