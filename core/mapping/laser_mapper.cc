#include "core/mapping/laser_mapper.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "core/grid/ray_trace.h"

namespace sonarfleet::mapping {

LaserMapper::LaserMapper(const grid::GridGeometry& geometry, const LaserMapperOptions& options)
    : options_(options), map_(geometry, [&] {
        grid::OccupancyGridOptions g;
        g.log_odds_min = options.log_odds_min;
        g.log_odds_max = options.log_odds_max;
        return g;
      }()) {}

void LaserMapper::Integrate(const sensors::LaserScan& scan, const geometry::Pose2& robot_in_map) {
  ++stats_.scans;
  const geometry::Pose2 laser = robot_in_map * scan.mount;
  if (!laser.IsFinite() || !std::isfinite(scan.angle_min_rad) || !std::isfinite(scan.angle_increment_rad) ||
      !std::isfinite(scan.range_max_m)) {
    ++stats_.invalid;
    return;
  }
  const grid::GridGeometry& g = map_.geometry();
  const Eigen::Vector2d origin = laser.translation();
  const int step = std::max(1, options_.beam_step);
  auto angle = [&](size_t i) {
    return laser.theta + scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
  };
  // Each return's end point, once: the grazing margin below looks at the neighbours'.
  std::vector<std::optional<Eigen::Vector2d>> ends(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); i += step) {
    const double r = scan.ranges[i];
    if (std::isfinite(r) && r >= scan.range_min_m && r <= scan.range_max_m)
      ends[i] = origin + r * Eigen::Vector2d(std::cos(angle(i)), std::sin(angle(i)));
  }
  // How much of a return's path is left uncleared: its last keep / sin(incidence) metres.
  auto kept_m = [&](size_t i) {
    if (!(options_.grazing_keep_cells > 0.0)) return 0.0;
    const Eigen::Vector2d& p = *ends[i];
    auto near = [&](size_t j) { return ends[j] && (*ends[j] - p).norm() <= options_.surface_neighbour_m; };
    const Eigen::Vector2d a = i >= static_cast<size_t>(step) && near(i - step) ? *ends[i - step] : p;
    const Eigen::Vector2d b = i + step < ends.size() && near(i + step) ? *ends[i + step] : p;
    const Eigen::Vector2d along = b - a;
    if (along.norm() < 1e-9) return 0.0;  // a lone return: only its own cell is kept
    const Eigen::Vector2d dir(std::cos(angle(i)), std::sin(angle(i)));
    const double sin_incidence = std::abs(dir.x() * along.y() - dir.y() * along.x()) / along.norm();
    return std::min(static_cast<double>(scan.ranges[i]),
                    options_.grazing_keep_cells * g.resolution_m / std::max(sin_incidence, 1e-3));
  };
  for (size_t i = 0; i < scan.ranges.size(); i += step) {
    ++stats_.beams;
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < 0.0) {
      ++stats_.invalid;
      continue;
    }
    if (r < scan.range_min_m) continue;
    const bool hit = r <= scan.range_max_m;
    hit ? ++stats_.returns : ++stats_.no_returns;
    const double reach = hit ? r : std::min(options_.no_return_clearing_range_m, scan.range_max_m);
    const double a = angle(i);
    const Eigen::Vector2d end = origin + reach * Eigen::Vector2d(std::cos(a), std::sin(a));
    const Eigen::Vector2i end_cell = g.WorldToCell(end);
    const double clear_to_m = hit ? r - kept_m(i) : reach;  // cells beyond, but the last, are left alone
    grid::TraceCells(g, origin, end, [&](int cx, int cy) {
      if (!g.Contains(cx, cy)) return true;
      const bool last = cx == end_cell.x() && cy == end_cell.y();
      if (last && hit)
        map_.AddLogOdds(cx, cy, static_cast<float>(options_.occupied_log_odds));
      else if (!hit || (g.CellCenter(cx, cy) - origin).norm() <= clear_to_m)
        map_.AddLogOdds(cx, cy, static_cast<float>(options_.free_log_odds));
      return true;
    });
  }
}

void LaserMapper::Integrate(const sensors::LaserScan& scan, const Trajectory& trajectory) {
  const auto pose = trajectory.At(scan.utime);
  if (!pose) {
    ++stats_.scans;
    ++stats_.no_pose;
    return;
  }
  Integrate(scan, *pose);
}

}  // namespace sonarfleet::mapping
