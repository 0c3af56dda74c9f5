#include "core/localization/rival_audit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "core/localization/travel.h"

namespace sonarfleet::localization {

RivalAudit::RivalAudit(const RivalAuditOptions& options, std::vector<AuditMount> mounts)
    : options_(options), mounts_(std::move(mounts)) {}

void RivalAudit::Clear() {
  scans_.clear();
  travel_m_ = 0.0;
  has_last_ = false;
}

double RivalAudit::history_m() const { return scans_.empty() ? 0.0 : travel_m_ - scans_.front().travel_m; }

void RivalAudit::AddScan(const geometry::Pose2& odom_pose, const std::vector<std::pair<int, double>>& readings_m) {
  if (has_last_) travel_m_ += FilterTravel(geometry::Between(last_odom_, odom_pose));
  last_odom_ = odom_pose;
  has_last_ = true;
  if (readings_m.empty()) return;
  if (!scans_.empty() && travel_m_ - scans_.back().travel_m < options_.scan_spacing_m) return;
  scans_.push_back({odom_pose, travel_m_, readings_m});
  if (travel_m_ - scans_.front().travel_m <= options_.history_m) return;
  size_t kept = 0;
  for (const Scan& s : scans_) kept += s.readings.size();
  const auto min_kept = static_cast<size_t>(std::max(0, options_.min_history_readings));
  while (travel_m_ - scans_.front().travel_m > options_.history_m && kept - scans_.front().readings.size() >= min_kept) {
    kept -= scans_.front().readings.size();
    scans_.pop_front();
  }
}

RivalAudit RivalAudit::Since(double span_m) const {
  RivalAudit copy = *this;
  while (!copy.scans_.empty() && travel_m_ - copy.scans_.front().travel_m > span_m) copy.scans_.pop_front();
  return copy;
}

std::vector<RivalAudit::Ray> RivalAudit::Rays(double span_m, int min_readings, const SonarLikelihood& likelihood) const {
  // The span that holds min_readings readings, newest scans first.
  size_t count = 0;
  for (auto it = scans_.rbegin(); it != scans_.rend() && count < static_cast<size_t>(std::max(0, min_readings)); ++it) {
    count += it->readings.size();
    span_m = std::max(span_m, travel_m_ - it->travel_m);
  }
  std::vector<Ray> rays;
  for (const Scan& s : scans_) {
    if (travel_m_ - s.travel_m > span_m) continue;
    const geometry::Pose2 rel = geometry::Between(last_odom_, s.odom);  // that scan, seen from now
    for (const auto& [index, range] : s.readings) {
      const auto m = std::find_if(mounts_.begin(), mounts_.end(), [&](const AuditMount& a) { return a.index == index; });
      if (m == mounts_.end()) continue;
      const geometry::Pose2 sensor = rel * m->pose;
      rays.push_back({static_cast<float>(sensor.x), static_cast<float>(sensor.y), static_cast<float>(sensor.theta),
                      likelihood.ReadingCode(range, range >= 0.0)});
    }
  }
  return rays;
}

double RivalAudit::ScoreRays(const std::vector<Ray>& rays, const geometry::Pose2& pose, const SonarRangeTable& table,
                             const SonarLikelihood& likelihood) {
  return ScoreRaysAt(rays, pose, std::cos(pose.theta), std::sin(pose.theta), table, likelihood);
}

double RivalAudit::ScoreRaysAt(const std::vector<Ray>& rays, const geometry::Pose2& pose, double cos_theta,
                               double sin_theta, const SonarRangeTable& table, const SonarLikelihood& likelihood) {
  const int bins = table.heading_bins();
  const double per_rad = bins / (2.0 * M_PI);
  const float c = static_cast<float>(cos_theta), s = static_cast<float>(sin_theta);
  const float px = static_cast<float>(pose.x), py = static_cast<float>(pose.y);
  // Bins counted from a multiple of `bins` far below zero, so the rounding is a plain cast.
  const double base = pose.theta * per_rad + 0.5 + 64.0 * bins;
  double ll = 0.0;
  for (const Ray& r : rays) {
    const float x = px + c * r.x - s * r.y;
    const float y = py + s * r.x + c * r.y;
    const int bin = static_cast<int>(base + r.theta * per_rad) % bins;
    ll += likelihood.LogLikelihood(table.Lookup(x, y, bin), r.reading_code);
  }
  return ll;
}

geometry::Pose2 RivalAudit::Refine(const std::vector<Ray>& rays, geometry::Pose2 pose, double* score,
                                   const SonarRangeTable& table, const SonarLikelihood& likelihood) const {
  // Coordinate descent from coarse to fine steps: the likelihood is flat between table
  // cells, so steps below a cell only help through the heading.
  double best = ScoreRays(rays, pose, table, likelihood);
  const double cell = table.options().cell_m;
  const double bin = 2.0 * M_PI / table.heading_bins();
  for (double scale : {2.0, 1.0, 0.5}) {
    const double steps[3] = {scale * cell, scale * cell, scale * 2.0 * bin};
    for (int round = 0; round < 4; ++round) {
      bool improved = false;
      for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
          geometry::Pose2 q = pose;
          (axis == 0 ? q.x : axis == 1 ? q.y : q.theta) += sign * steps[axis];
          q.theta = geometry::NormalizeAngle(q.theta);
          const double v = ScoreRays(rays, q, table, likelihood);
          if (v > best) {
            best = v;
            pose = q;
            improved = true;
          }
        }
      }
      if (!improved) break;
    }
  }
  *score = best;
  return pose;
}

geometry::Pose2 RivalAudit::Polish(const std::vector<Ray>& rays, const geometry::Pose2& around, double* score,
                                   const SonarRangeTable& table, const SonarLikelihood& likelihood) const {
  geometry::Pose2 start = around;
  double start_score = -std::numeric_limits<double>::infinity();
  const int n_xy = static_cast<int>(std::lround(options_.polish_m / options_.polish_step_m));
  const int n_th = static_cast<int>(std::lround(options_.polish_rad / options_.polish_step_rad));
  for (int i = -n_xy; i <= n_xy; ++i)
    for (int j = -n_xy; j <= n_xy; ++j)
      for (int k = -n_th; k <= n_th; ++k) {
        const geometry::Pose2 q{around.x + i * options_.polish_step_m, around.y + j * options_.polish_step_m,
                                geometry::NormalizeAngle(around.theta + k * options_.polish_step_rad)};
        const double v = ScoreRays(rays, q, table, likelihood);
        if (v > start_score) {
          start_score = v;
          start = q;
        }
      }
  return Refine(rays, start, score, table, likelihood);
}

RivalAuditResult RivalAudit::Audit(const geometry::Pose2& estimate, const SonarRangeTable& table,
                                   const SonarLikelihood& likelihood) const {
  RivalAuditResult result;
  const std::vector<Ray> all = Rays(options_.history_m, options_.min_history_readings, likelihood);
  const std::vector<Ray> coarse = Rays(options_.coarse_history_m, options_.min_coarse_readings, likelihood);
  result.readings = static_cast<int>(all.size());
  result.history_m = history_m();
  if (all.empty() || coarse.empty()) return result;
  result.valid = true;
  // The estimate may lag the truth by a few cells (near walls the cloud is sharp): it is
  // judged at its best nearby, as the best rivals are.
  result.estimate = Polish(all, estimate, &result.estimate_log_likelihood, table, likelihood);

  // Global pass, first on the readings of the last quick_history_m at every cell and
  // heading (the quick_keep best are kept), then on the last coarse_history_m; the best
  // of each bucket is refined.
  const std::vector<Ray> quick = Rays(options_.quick_history_m, options_.min_quick_readings, likelihood);
  const grid::GridGeometry& g = table.geometry();
  const int stride = std::max(1, static_cast<int>(std::lround(options_.coarse_cell_m / g.resolution_m)));
  const int headings = std::max(1, options_.coarse_heading_bins);
  using Scored = std::pair<double, geometry::Pose2>;
  const auto worse = [](const Scored& a, const Scored& b) { return a.first > b.first; };  // min-heap on score
  std::vector<Scored> best;  // heap of the quick_keep best
  const size_t quick_keep = static_cast<size_t>(std::max(1, options_.quick_keep));
  best.reserve(quick_keep + 1);
  for (int h = 0; h < headings; ++h) {
    const double theta = geometry::NormalizeAngle(2.0 * M_PI * h / headings);
    const double cos_t = std::cos(theta), sin_t = std::sin(theta);
    for (const int32_t cell : table.robot_cells()) {
      const int cx = cell % g.width, cy = cell / g.width;
      if (cx % stride != 0 || cy % stride != 0) continue;
      const Eigen::Vector2d c = g.CellCenter(cx, cy);
      const geometry::Pose2 pose{c.x(), c.y(), theta};
      const double v = ScoreRaysAt(quick.empty() ? coarse : quick, pose, cos_t, sin_t, table, likelihood);
      if (best.size() < quick_keep) {
        best.emplace_back(v, pose);
        std::push_heap(best.begin(), best.end(), worse);
      } else if (v > best.front().first) {
        std::pop_heap(best.begin(), best.end(), worse);
        best.back() = {v, pose};
        std::push_heap(best.begin(), best.end(), worse);
      }
    }
  }
  std::map<std::tuple<int, int, int>, Scored> buckets;
  for (const Scored& q : best) {
    const geometry::Pose2& pose = q.second;
    const double v = ScoreRays(coarse, pose, table, likelihood);
    const auto key = std::make_tuple(static_cast<int>(std::floor(pose.x / options_.rival_bucket_m)),
                                     static_cast<int>(std::floor(pose.y / options_.rival_bucket_m)),
                                     static_cast<int>(std::floor((pose.theta + M_PI) / options_.rival_bucket_rad)));
    auto it = buckets.find(key);
    if (it == buckets.end()) buckets.emplace(key, Scored{v, pose});
    else if (v > it->second.first) it->second = {v, pose};
  }
  std::vector<Scored> candidates;
  candidates.reserve(buckets.size());
  for (const auto& [key, value] : buckets) candidates.push_back(value);
  const size_t keep = std::min<size_t>(candidates.size(), static_cast<size_t>(std::max(0, options_.refine_candidates)));
  std::partial_sort(candidates.begin(), candidates.begin() + keep, candidates.end(), worse);  // best first

  // Refined on the whole history; the best few that are not the estimate's place are
  // polished like the estimate, and the rival is the best of them.
  const auto elsewhere = [&](const geometry::Pose2& q) {
    return std::hypot(q.x - result.estimate.x, q.y - result.estimate.y) > options_.rival_min_distance_m ||
           std::abs(geometry::NormalizeAngle(q.theta - result.estimate.theta)) > options_.rival_min_angle_rad;
  };
  std::vector<Scored> refined;
  for (size_t i = 0; i < keep; ++i) {
    double v = 0.0;
    const geometry::Pose2 q = Refine(all, candidates[i].second, &v, table, likelihood);
    if (elsewhere(q)) refined.emplace_back(v, q);
  }
  const size_t polish = std::min<size_t>(refined.size(), static_cast<size_t>(std::max(0, options_.polish_candidates)));
  std::partial_sort(refined.begin(), refined.begin() + polish, refined.end(), worse);
  for (size_t i = 0; i < polish; ++i) {
    double v = 0.0;
    const geometry::Pose2 q = Polish(all, refined[i].second, &v, table, likelihood);
    if (elsewhere(q) && (!result.rival || v > result.rival_log_likelihood)) {
      result.rival = q;
      result.rival_log_likelihood = v;
    }
  }
  return result;
}

}  // namespace sonarfleet::localization
