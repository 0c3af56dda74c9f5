#include "core/planning/path_smoother.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::planning {

namespace {

constexpr double kConvergedStepM = 1e-4;  // smoothing stops when no point moves more

std::vector<Eigen::Vector2d> Resample(const std::vector<Eigen::Vector2d>& points, double spacing_m) {
  std::vector<Eigen::Vector2d> out;
  if (points.empty()) return out;
  out.push_back(points.front());
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d d = points[i] - points[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / spacing_m)));
    for (int k = 1; k <= n; ++k) out.push_back(points[i - 1] + d * (static_cast<double>(k) / n));
  }
  return out;
}

std::vector<geometry::Pose2> WithHeadings(const std::vector<Eigen::Vector2d>& p) {
  std::vector<geometry::Pose2> poses;
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    if (n >= 2) d = p[std::min(i + 1, n - 1)] - p[i == 0 ? 0 : i - 1];
    const double theta = d.squaredNorm() > 0 ? std::atan2(d.y(), d.x()) : (poses.empty() ? 0.0 : poses.back().theta);
    poses.emplace_back(p[i].x(), p[i].y(), theta);
  }
  return poses;
}

}  // namespace

double PolylineLength(const std::vector<Eigen::Vector2d>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

double PolylineCost(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points) {
  double cost = 0.0;
  for (size_t i = 1; i < points.size(); ++i) cost += costmap.SegmentCost(points[i - 1], points[i]);
  return cost;
}

std::vector<Eigen::Vector2d> ShortcutPath(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points,
                                          double max_cost_increase) {
  const size_t n = points.size();
  if (n <= 2) return points;
  // prefix[i]: cost of the raw path up to vertex i.
  std::vector<double> prefix(n, 0.0);
  for (size_t i = 1; i < n; ++i) prefix[i] = prefix[i - 1] + costmap.SegmentCost(points[i - 1], points[i]);
  std::vector<Eigen::Vector2d> out = {points.front()};
  size_t i = 0;
  while (i + 1 < n) {
    size_t best = i + 1;
    // Scan forward until line of sight is lost; keep the farthest vertex whose shortcut
    // is cheap enough.
    for (size_t j = i + 2; j < n; ++j) {
      const double cost = costmap.SegmentCost(points[i], points[j]);
      if (!std::isfinite(cost)) break;
      if (cost <= (1.0 + max_cost_increase) * (prefix[j] - prefix[i]) + 1e-9) best = j;
    }
    out.push_back(points[best]);
    i = best;
  }
  return out;
}

SmoothedPath SmoothPath(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points,
                        const PathSmootherOptions& options) {
  SmoothedPath result;
  if (points.empty()) return result;
  const double raw_length = PolylineLength(points);
  std::vector<Eigen::Vector2d> shortcut =
      options.shortcut ? ShortcutPath(costmap, points, options.max_cost_increase) : points;
  std::vector<Eigen::Vector2d> best = shortcut;
  if (options.smooth && shortcut.size() >= 2) {
    std::vector<Eigen::Vector2d> p = Resample(shortcut, options.resample_spacing_m);
    const size_t n = p.size();
    std::vector<double> clearance(n);
    Eigen::Vector2d gradient;
    for (size_t i = 0; i < n; ++i) clearance[i] = costmap.ClearanceWithGradient(p[i], &gradient);
    // A segment is free when every cell it touches is: certainly so when both ends are far
    // enough from obstacles (the distance field is 1-Lipschitz; the margin covers half the
    // segment, a touched cell centre's offset from the segment and the interpolation error)
    // and well inside the grid (the distance field ignores the border); otherwise walk its
    // cells.
    const grid::GridGeometry& geo = costmap.geometry();
    const double res = geo.resolution_m;
    auto inside = [&geo](const Eigen::Vector2d& q, double margin_cells) {
      const Eigen::Vector2d g = geo.WorldToGrid(q);
      return g.x() >= margin_cells && g.y() >= margin_cells && g.x() <= geo.width - margin_cells &&
             g.y() <= geo.height - margin_cells;
    };
    auto segment_free = [&](const Eigen::Vector2d& a, double clearance_a, const Eigen::Vector2d& b, double clearance_b) {
      const double half_length = 0.5 * (b - a).norm();
      const double margin = costmap.inscribed_radius_m() + half_length + 1.5 * res;
      const double border_cells = half_length / res + 2.0;
      if (std::min(clearance_a, clearance_b) > margin && inside(a, border_cells) && inside(b, border_cells)) return true;
      return costmap.SegmentIsTraversable(a, b);
    };
    for (int it = 0; it < options.iterations; ++it) {
      double max_step_sq = 0.0;
      for (size_t i = 1; i + 1 < n; ++i) {  // Gauss-Seidel: uses the neighbours' new positions
        const Eigen::Vector2d laplacian = p[i - 1] + p[i + 1] - 2.0 * p[i];
        Eigen::Vector2d step = options.smoothness_weight * laplacian;
        const double missing = options.desired_clearance_m - clearance[i];
        if (missing > 0) {
          costmap.ClearanceWithGradient(p[i], &gradient);
          step += options.clearance_weight * missing * gradient;
        }
        if (step.squaredNorm() < 1e-12) continue;
        const Eigen::Vector2d candidate = p[i] + step;
        const double candidate_clearance = costmap.ClearanceWithGradient(candidate, &gradient);
        if (segment_free(p[i - 1], clearance[i - 1], candidate, candidate_clearance) &&
            segment_free(candidate, candidate_clearance, p[i + 1], clearance[i + 1])) {
          p[i] = candidate;
          clearance[i] = candidate_clearance;
          max_step_sq = std::max(max_step_sq, step.squaredNorm());
        }
      }
      if (max_step_sq < kConvergedStepM * kConvergedStepM) break;
    }
    // Keep the smoothed path only if it honours the guarantees.
    const double shortcut_cost = PolylineCost(costmap, shortcut);
    const double cost = PolylineCost(costmap, p);
    if (PolylineLength(p) <= raw_length && std::isfinite(cost) &&
        cost <= (1.0 + options.max_cost_increase) * shortcut_cost)
      best = std::move(p);
  }
  result.poses = WithHeadings(best);
  result.length_m = PolylineLength(best);
  result.cost_m = PolylineCost(costmap, best);
  return result;
}

}  // namespace sonarfleet::planning
