#include "core/calibration/sonar_observations.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

namespace {

// Grows `line`'s extent to cover `other`'s endpoints projected onto it.
void ExtendLine(Line2* line, const Line2& other) {
  const Eigen::Vector2d dir = (line->b - line->a).normalized();
  const Eigen::Vector2d foot = line->offset_m * line->normal;
  double lo = (line->a - foot).dot(dir), hi = (line->b - foot).dot(dir);
  for (const Eigen::Vector2d& p : {other.a, other.b}) {
    lo = std::min(lo, (p - foot).dot(dir));
    hi = std::max(hi, (p - foot).dot(dir));
  }
  line->a = foot + lo * dir;
  line->b = foot + hi * dir;
}

// Whether the laser saw the wall near its perpendicular foot (within margin_m of the
// segment). Lines seen only at grazing incidence are tilted by the surface's texture
// and left to the wall map.
bool SeenFaceOn(const Line2& line_in_laser, double margin_m) {
  const Eigen::Vector2d foot = line_in_laser.offset_m * line_in_laser.normal;
  const Eigen::Vector2d dir = line_in_laser.b - line_in_laser.a;
  const double len = dir.norm();
  if (len < 1e-9) return false;
  const double s = (foot - line_in_laser.a).dot(dir) / len;
  return s >= -margin_m && s <= len + margin_m;
}

}  // namespace

SonarDataset BuildSonarObservations(const std::vector<sensors::LaserScan>& scans,
                                    const std::vector<sensors::SonarScan>& sonar,
                                    const std::vector<geometry::StampedPose>& reference, const std::vector<geometry::StampedPose>& odometry,
                                    const SonarObservationOptions& o) {
  SonarDataset out;
  const auto gap_us = static_cast<int64_t>(o.max_gap_s * 1e6);
  const auto offset_us = static_cast<int64_t>(o.max_time_offset_s * 1e6);
  // Lines of every scan in the base frame; in the reference frame for the wall map.
  std::vector<std::vector<Line2>> base_lines(scans.size());
  std::vector<std::vector<Line2>> world_lines;
  std::vector<int64_t> times(scans.size());
  // The wall map lives in the frame of the first reference pose: inside the room, so no
  // wall passes near its origin (where a line's normal would flip with noise).
  const geometry::Pose2 anchor_inv = reference.empty() ? geometry::Pose2() : reference.front().pose.Inverse();
  auto reference_at = [&](int64_t t) -> std::optional<geometry::Pose2> {
    const auto p = InterpolatePose(reference, t, gap_us);
    if (!p) return std::nullopt;
    return anchor_inv * *p;
  };
  for (size_t k = 0; k < scans.size(); ++k) {
    times[k] = scans[k].utime;
    for (const Line2& l : ExtractLines(ScanPoints(scans[k]), o.lines)) {
      if (SeenFaceOn(l, o.face_on_margin_m)) base_lines[k].push_back(TransformLine(l, scans[k].mount));
    }
    out.num_scans_with_lines += base_lines[k].empty() ? 0 : 1;
    if (!o.use_wall_map) continue;
    const auto pose = reference_at(scans[k].utime);
    if (!pose) continue;
    world_lines.emplace_back();
    for (const Line2& l : base_lines[k]) world_lines.back().push_back(TransformLine(l, *pose));
  }
  out.num_scans = static_cast<int>(scans.size());
  if (o.use_wall_map) out.walls = FuseWalls(world_lines, o.walls);

  auto same = [&](const Line2& x, const Line2& y) {
    return x.normal.dot(y.normal) >= std::cos(o.same_line_angle_rad) &&
           std::abs(x.offset_m - y.offset_m) <= o.same_line_offset_m;
  };
  for (const sensors::SonarScan& ss : sonar) {
    for (const sensors::SonarMeasurement& m : ss.readings) {
      if (m.status != sensors::SonarStatus::kValid) continue;
      ++out.num_readings;
      const int64_t t = m.fired_utime != 0 ? m.fired_utime : ss.utime;
      if (times.empty()) {
        ++out.num_without_scan;
        continue;
      }
      // The nearest scan in time.
      const size_t i = std::lower_bound(times.begin(), times.end(), t) - times.begin();
      size_t k = i;
      if (i == times.size() || (i > 0 && t - times[i - 1] < times[i] - t)) k = i - 1;
      if (std::llabs(times[k] - t) > offset_us) {
        ++out.num_without_scan;
        continue;
      }
      const auto odo_scan = InterpolatePose(odometry, times[k], gap_us);
      const auto odo_now = InterpolatePose(odometry, t, gap_us);
      const auto ref_now = o.use_wall_map ? reference_at(t) : std::nullopt;
      if (!odo_scan || !odo_now || (o.use_wall_map && !ref_now)) {
        ++out.num_without_pose;
        continue;
      }
      SonarObservation ob;
      ob.sonar_index = m.index;
      ob.utime = t;
      ob.range_m = m.range_m;
      const geometry::Pose2 now_from_scan = geometry::Between(*odo_now, *odo_scan);
      for (const Line2& l : base_lines[k]) ob.lines.push_back(TransformLine(l, now_from_scan));
      if (o.use_wall_map) {
        const geometry::Pose2 base_from_world = ref_now->Inverse();
        const size_t num_scan_lines = ob.lines.size();
        for (const Line2& w : out.walls) {
          Line2 l = TransformLine(w, base_from_world);
          bool seen = false;
          for (size_t j = 0; j < num_scan_lines && !seen; ++j) {
            if (!same(l, ob.lines[j])) continue;
            // The scan's own line is the better estimate of the wall now, but the wall map
            // knows how far the wall goes beyond what this scan saw.
            seen = true;
            ExtendLine(&ob.lines[j], l);
          }
          if (seen) continue;
          l.std_m = o.reference_std_m;
          ob.lines.push_back(l);
        }
      }
      if (!ob.lines.empty()) out.observations.push_back(std::move(ob));
    }
  }
  return out;
}

}  // namespace sonarfleet::calibration
