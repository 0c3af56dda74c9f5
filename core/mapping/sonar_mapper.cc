#include "core/mapping/sonar_mapper.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/grid/ray_trace.h"
#include "core/grid/wall_normal.h"

namespace sonarfleet::mapping {

namespace {

grid::OccupancyGridOptions GridOptions(const SonarMapperOptions& o) {
  grid::OccupancyGridOptions g;
  g.log_odds_min = o.log_odds_min;
  g.log_odds_max = o.log_odds_max;
  return g;
}

}  // namespace

SonarMapper::SonarMapper(const grid::GridGeometry& geometry, const robot::RobotModel& model,
                         const SonarMapperOptions& options)
    : model_(model),
      options_(options),
      map_(geometry, GridOptions(options)),
      votes_(static_cast<size_t>(std::max(0, geometry.num_cells())), 0.f),
      stamp_(static_cast<size_t>(std::max(0, geometry.num_cells())), 0) {
  cos_critical_ = std::cos(std::max(0.0, model_.sonar.model.critical_angle_rad - options_.critical_angle_margin_rad));
}

void SonarMapper::SetStructureMap(std::shared_ptr<const grid::OccupancyGrid> structure) {
  assert(!structure || structure->geometry() == map_.geometry());
  structure_ = std::move(structure);
}

void SonarMapper::SetArcSupport(std::shared_ptr<const std::vector<float>> support) {
  assert(!support || support->size() == votes_.size());
  const int w = options_.arc_support_window_cells;
  if (support && w > 0 && !support->empty()) {
    // Each cell's support: the best within +- w cells (a grey-level dilation), once per pass.
    const cv::Mat votes(map_.height(), map_.width(), CV_32F, const_cast<float*>(support->data()));
    auto window = std::make_shared<std::vector<float>>(support->size());
    cv::Mat best(map_.height(), map_.width(), CV_32F, window->data());
    cv::dilate(votes, best, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * w + 1, 2 * w + 1)));
    support = std::move(window);
  }
  support_ = std::move(support);
}

bool SonarMapper::IsWall(int cx, int cy) const {
  const grid::OccupancyGrid& s = structure_ ? *structure_ : map_;
  return s.geometry().Contains(cx, cy) && s.LogOdds(cx, cy) > options_.structure_log_odds;
}

bool SonarMapper::IsGrazing(const Eigen::Vector2d& sensor, int cx, int cy) const {
  const auto normal = grid::LocalWallNormal([&](int x, int y) { return IsWall(x, y); }, cx, cy,
                                             options_.normal_window_cells);
  if (!normal) return false;  // a blob or a corner: it echoes from most sides
  const Eigen::Vector2d beam = Eigen::Vector2d(cx + 0.5, cy + 0.5) - sensor;
  const double len = beam.norm();
  if (len <= 0.0) return false;
  return std::abs(beam.dot(*normal)) / len < cos_critical_;
}

grid::GridGeometry SonarMapper::UnitGeometry() const {
  // The map's cells in grid units (unit cells, no origin): rays are traced in those.
  grid::GridGeometry unit;
  unit.resolution_m = 1.0;
  unit.width = map_.width();
  unit.height = map_.height();
  return unit;
}

void SonarMapper::IntegrateReading(const geometry::Pose2& sensor_in_map, double range_m,
                                   sensors::SonarStatus status) {
  ++stats_.readings;
  const sensors::SonarModelOptions& so = model_.sonar.model;
  if (!sensor_in_map.IsFinite()) {
    ++stats_.invalid;
    return;
  }
  bool echo = false;
  switch (status) {
    case sensors::SonarStatus::kValid:
      if (!std::isfinite(range_m) || range_m < 0.0) {
        ++stats_.invalid;
        return;
      }
      if (range_m < so.min_range_m) {
        ++stats_.too_close;
        return;
      }
      // An "echo" beyond the sensor's range is no information about an obstacle.
      echo = range_m <= so.max_range_m;
      break;
    case sensors::SonarStatus::kNoEcho:
      break;
    case sensors::SonarStatus::kTooClose:
      ++stats_.too_close;
      return;
    default:
      ++stats_.invalid;
      return;
  }
  echo ? ++stats_.echoes : ++stats_.no_echo;

  const grid::GridGeometry& g = map_.geometry();
  const double res = g.resolution_m;
  const Eigen::Vector2d s = g.WorldToGrid(sensor_in_map.translation());
  const double th = sensor_in_map.theta - g.origin.theta;
  const double beta = so.half_angle_rad;
  const double thick_c = options_.arc_half_thickness_m / res;
  const double range_c = range_m / res;
  const double reach_c = echo ? range_c + thick_c : std::min(options_.no_echo_clearing_range_m, so.max_range_m) / res;
  const double min_c = so.min_range_m / res;

  // Rays fan across the cone, half a cell apart at its far end, and stop at a known wall:
  // sound does not pass through one, so what lies behind it (in the shadow of a wall the
  // pulse grazed, or a late multi-path echo's arc) learns nothing from this reading. Each
  // cell is updated once per reading, with the weights of its own centre.
  ++reading_id_;
  arc_.clear();
  const grid::GridGeometry unit = UnitGeometry();
  const Eigen::Vector2d axis(std::cos(th), std::sin(th));
  const double free_ref = echo ? range_c : reach_c;
  const double free_scale = echo ? 1.0 : options_.no_echo_weight;
  const double fall = 1.0 - options_.free_range_weight_at_echo;
  const double free_below = grid::ProbabilityToLogOdds(map_.options().free_threshold);
  const bool paint_arc = range_m <= options_.max_occupied_range_m;
  const int num_rays = std::max(2, static_cast<int>(std::ceil(2.0 * beta * reach_c / 0.5)) + 1);
  for (int k = 0; k < num_rays; ++k) {
    const double a = th - beta + 2.0 * beta * k / (num_rays - 1);
    const Eigen::Vector2d end = s + reach_c * Eigen::Vector2d(std::cos(a), std::sin(a));
    grid::TraceCells(unit, s, end, [&](int cx, int cy) {
      if (!g.Contains(cx, cy)) return false;
      const int i = g.Index(cx, cy);
      const bool wall = IsWall(cx, cy);
      if (stamp_[i] == reading_id_) return !wall;
      stamp_[i] = reading_id_;
      const Eigen::Vector2d v(cx + 0.5 - s.x(), cy + 0.5 - s.y());
      const double d = v.norm();
      const double along = v.dot(axis);
      if (d < min_c || d > reach_c || along < d * std::cos(beta)) return !wall;
      const double phi = std::atan2(axis.x() * v.y() - axis.y() * v.x(), along);
      const double w_angle = 1.0 - (phi / beta) * (phi / beta);  // Moravec & Elfes 1985
      if (echo && d >= range_c - thick_c) {
        if (!paint_arc) return true;
        // The echo came from somewhere on the arc; hardly from a cell known to be empty.
        const grid::OccupancyGrid& known = structure_ ? *structure_ : map_;
        const double w_known = known.LogOdds(cx, cy) < free_below ? options_.arc_weight_on_free : 1.0;
        arc_.push_back({i, static_cast<float>(options_.occupied_log_odds * w_angle * w_known),
                        static_cast<float>(w_angle)});
        return true;
      }
      if (wall && options_.protect_grazing_walls && IsGrazing(s, cx, cy)) {
        ++stats_.cells_protected;
        return false;
      }
      const double r = d / free_ref;
      const double w_range = 1.0 - fall * r * r;
      map_.AddLogOdds(cx, cy, static_cast<float>(options_.free_log_odds * w_angle * w_range * free_scale));
      if (wall && options_.skip_occluded_arcs) {
        ++stats_.rays_stopped;
        return false;
      }
      return true;
    });
  }
  PaintArc();
}

void SonarMapper::PaintArc() {
  if (arc_.empty()) return;
  float total = 0.f, best = 0.f;
  for (const ArcCell& c : arc_) {
    total += c.weight;
    if (support_) best = std::max(best, (*support_)[static_cast<size_t>(c.index)]);
  }
  const float keep_from = static_cast<float>(options_.arc_support_fraction) * best;
  const int width = map_.width();
  for (const ArcCell& c : arc_) {
    if (total > 0.f) votes_[static_cast<size_t>(c.index)] += c.weight / total;
    if (support_ && best > 0.f && (*support_)[static_cast<size_t>(c.index)] < keep_from) {
      ++stats_.arc_cells_dropped;
      continue;
    }
    map_.AddLogOdds(c.index % width, c.index / width, c.log_odds);
  }
}

void SonarMapper::IntegrateMounted(const sensors::SonarMeasurement& m, const geometry::Pose2& robot_in_map) {
  const auto& mounts = model_.sonar.mounts;
  const auto it = std::find_if(mounts.begin(), mounts.end(), [&](const robot::SonarMount& s) { return s.index == m.index; });
  if (it == mounts.end()) {
    ++stats_.readings;
    ++stats_.unknown_sonar;
    return;
  }
  IntegrateReading(robot_in_map * it->pose, m.range_m, m.status);
}

void SonarMapper::Integrate(const sensors::SonarScan& scan, const geometry::Pose2& robot_in_map) {
  for (const auto& m : scan.readings) IntegrateMounted(m, robot_in_map);
}

void SonarMapper::Integrate(const sensors::SonarScan& scan, const Trajectory& trajectory) {
  for (const auto& m : scan.readings) {
    const int64_t t = m.fired_utime > 0 ? m.fired_utime : scan.utime;
    const auto pose = trajectory.At(t);
    if (!pose) {
      ++stats_.readings;
      ++stats_.no_pose;
      continue;
    }
    IntegrateMounted(m, *pose);
  }
}

std::unique_ptr<SonarMapper> BuildSonarMap(const grid::GridGeometry& geometry, const robot::RobotModel& model,
                                           const SonarMapperOptions& options,
                                           const std::vector<sensors::SonarScan>& scans,
                                           const Trajectory& trajectory, int passes,
                                           const std::function<void(double)>& progress) {
  std::unique_ptr<SonarMapper> mapper;
  for (int pass = 0; pass < std::max(1, passes); ++pass) {
    auto next = std::make_unique<SonarMapper>(geometry, model, options);
    if (mapper) {
      next->SetStructureMap(std::make_shared<const grid::OccupancyGrid>(mapper->map()));
      next->SetArcSupport(std::make_shared<const std::vector<float>>(mapper->arc_votes()));
    }
    mapper = std::move(next);
    for (size_t i = 0; i < scans.size(); ++i) {
      mapper->Integrate(scans[i], trajectory);
      if (progress && i % 512 == 0) progress((pass + static_cast<double>(i) / scans.size()) / passes);
    }
  }
  if (progress) progress(1.0);
  return mapper;
}

}  // namespace sonarfleet::mapping
