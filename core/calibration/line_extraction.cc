#include "core/calibration/line_extraction.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace sonarfleet::calibration {

namespace {

// Least-squares line through points[begin, end) (cv::fitLine, L2).
Line2 Fit(const std::vector<Eigen::Vector2d>& points, size_t begin, size_t end, double inlier_m) {
  std::vector<cv::Point2f> pts;
  pts.reserve(end - begin);
  for (size_t i = begin; i < end; ++i) pts.emplace_back(float(points[i].x()), float(points[i].y()));
  cv::Vec4f f;
  cv::fitLine(pts, f, cv::DIST_L2, 0, 0.001, 0.001);
  const Eigen::Vector2d dir(f[0], f[1]);
  const Eigen::Vector2d p0(f[2], f[3]);
  Line2 l;
  l.normal = Eigen::Vector2d(-dir.y(), dir.x()).normalized();
  l.offset_m = l.normal.dot(p0);
  if (l.offset_m < 0) {
    l.normal = -l.normal;
    l.offset_m = -l.offset_m;
  }
  double ss = 0.0;
  for (size_t i = begin; i < end; ++i) {
    const double e = l.normal.dot(points[i]) - l.offset_m;
    ss += e * e;
    if (std::abs(e) <= inlier_m) ++l.num_inliers;
  }
  l.rms_m = std::sqrt(ss / double(end - begin));
  auto project = [&](const Eigen::Vector2d& p) { return p - (l.normal.dot(p) - l.offset_m) * l.normal; };
  l.a = project(points[begin]);
  l.b = project(points[end - 1]);
  return l;
}

// Recursive split of [begin, end) at the point farthest from the chord.
void Split(const std::vector<Eigen::Vector2d>& points, size_t begin, size_t end, const LineExtractionOptions& o,
           std::vector<std::pair<size_t, size_t>>* out) {
  if (end - begin < size_t(std::max(2, o.min_points))) return;
  const Eigen::Vector2d a = points[begin], b = points[end - 1];
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  size_t worst = begin;
  double worst_dist = 0.0;
  for (size_t i = begin + 1; i + 1 < end; ++i) {
    const Eigen::Vector2d v = points[i] - a;
    const double dist = len > 1e-9 ? std::abs(d.x() * v.y() - d.y() * v.x()) / len : v.norm();
    if (dist > worst_dist) {
      worst_dist = dist;
      worst = i;
    }
  }
  if (worst_dist <= o.split_distance_m) {
    out->emplace_back(begin, end);
    return;
  }
  Split(points, begin, worst, o, out);
  Split(points, worst + 1, end, o, out);
}

}  // namespace

std::vector<Eigen::Vector2d> ScanPoints(const sensors::LaserScan& scan) {
  std::vector<Eigen::Vector2d> points;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min_m || r >= scan.range_max_m) continue;
    const double a = scan.angle_min_rad + double(i) * scan.angle_increment_rad;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return points;
}

std::vector<Line2> ExtractLines(const std::vector<Eigen::Vector2d>& points, const LineExtractionOptions& o) {
  // 1. Clusters: runs of points without a jump.
  std::vector<std::pair<size_t, size_t>> pieces;
  size_t begin = 0;
  for (size_t i = 1; i <= points.size(); ++i) {
    const bool jump = i == points.size() ||
                      (points[i] - points[i - 1]).norm() > o.max_gap_m + o.max_gap_per_m * points[i].norm();
    if (!jump) continue;
    // 2. Split each cluster.
    Split(points, begin, i, o, &pieces);
    begin = i;
  }
  // 3. Merge neighbours that are one line after all.
  std::vector<std::pair<size_t, size_t>> merged;
  for (const auto& p : pieces) {
    if (!merged.empty()) {
      auto& last = merged.back();
      const bool adjacent = p.first - last.second <= 2 &&
                            (points[p.first] - points[last.second - 1]).norm() <=
                                o.max_gap_m + o.max_gap_per_m * points[p.first].norm();
      if (adjacent) {
        const Line2 x = Fit(points, last.first, last.second, o.split_distance_m);
        const Line2 y = Fit(points, p.first, p.second, o.split_distance_m);
        if (x.normal.dot(y.normal) >= std::cos(o.merge_angle_rad) &&
            std::abs(x.offset_m - y.offset_m) <= o.merge_offset_m) {
          last.second = p.second;
          continue;
        }
      }
    }
    merged.push_back(p);
  }
  std::vector<Line2> lines;
  for (const auto& p : merged) {
    Line2 l = Fit(points, p.first, p.second, o.split_distance_m);
    if (l.num_inliers >= o.min_points && l.length() >= o.min_length_m) lines.push_back(l);
  }
  std::sort(lines.begin(), lines.end(), [](const Line2& x, const Line2& y) { return x.num_inliers > y.num_inliers; });
  return lines;
}

std::optional<Line2> DominantLine(const std::vector<Line2>& lines) {
  if (lines.empty()) return std::nullopt;
  return *std::max_element(lines.begin(), lines.end(),
                           [](const Line2& x, const Line2& y) { return x.num_inliers < y.num_inliers; });
}

Line2 TransformLine(const Line2& line, const geometry::Pose2& t) {
  Line2 out = line;
  out.normal = t.rotation() * line.normal;
  out.offset_m = line.offset_m + out.normal.dot(t.translation());
  if (out.offset_m < 0) {
    out.normal = -out.normal;
    out.offset_m = -out.offset_m;
  }
  out.a = t * line.a;
  out.b = t * line.b;
  return out;
}

}  // namespace sonarfleet::calibration
