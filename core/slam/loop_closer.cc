#include "core/slam/loop_closer.h"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

ScanMatcherOptions VerificationMatcher(const LoopCloserOptions& o) {
  ScanMatcherOptions m;
  m.search_linear_window_m = o.max_search_window_m;
  m.search_angular_window_rad = o.search_angular_window_rad;
  m.prior_translation_weight = m.prior_rotation_weight = 0;  // the graph's guess is no measurement
  m.prior_score_weight = 0.01;                                // only breaks ties towards the guess
  m.prior_sigma_m = 1.0;
  m.prior_sigma_rad = 0.3;
  m.num_candidates = 3;
  m.min_points = o.min_points;
  // The local map covers a few scans: endpoints beyond what they observed carry no
  // information but would be pulled onto its edge (scan_matcher.h), biasing the closure.
  m.observed_endpoints_only = true;
  return m;
}

MultiResolutionGridOptions LocalMapOptions(MultiResolutionGridOptions o) {
  o.growth_margin_m = std::min(o.growth_margin_m, 2.0);  // a local map is a few scans: keep it small
  return o;
}

Eigen::Matrix3d Diagonal(double sx, double sy, double st) { return Eigen::Vector3d(sx, sy, st).asDiagonal(); }

}  // namespace

LoopCloser::LoopCloser(const LoopCloserOptions& options) : options_(options), graph_(options.graph) {}

void LoopCloser::AddScan(const Pose2& pose, const Eigen::Matrix3d& covariance,
                         const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& ray_origin,
                         bool degenerate) {
  const int scan = static_cast<int>(scan_front_end_.size());
  if (!scan_front_end_.empty())
    travelled_m_ += (pose.translation() - scan_front_end_.back().translation()).norm();
  scan_front_end_.push_back(pose);
  bool key = keyframes_.empty();
  if (!key) {
    const Pose2 moved = geometry::Between(keyframes_.back().front_end_pose, pose);
    key = std::hypot(moved.x, moved.y) >= options_.keyframe_distance_m ||
          std::abs(geometry::NormalizeAngle(moved.theta)) >= options_.keyframe_angle_rad;
  }
  if (key) {
    AddKeyframe(scan, pose, covariance, points, ray_origin);
    const int k = static_cast<int>(keyframes_.size()) - 1;
    if (!degenerate && static_cast<int>(keyframes_.back().points.size()) >= options_.min_points && SearchClosures(k))
      OptimiseGraph(options_.optimise_max_iterations);
  }
  scan_keyframe_.push_back(static_cast<int>(keyframes_.size()) - 1);
}

void LoopCloser::AddKeyframe(int scan, const Pose2& pose, const Eigen::Matrix3d& covariance,
                             const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& ray_origin) {
  Keyframe kf;
  kf.scan = scan;
  kf.front_end_pose = pose;
  kf.points.reserve(points.size());
  for (const auto& p : points)
    if ((p - ray_origin).norm() <= options_.max_keyframe_range_m) kf.points.push_back(p);
  kf.ray_origin = ray_origin;
  kf.travelled_m = travelled_m_;
  if (keyframes_.empty()) {
    graph_.AddNode(pose);
  } else {
    const Keyframe& prev = keyframes_.back();
    const int from = static_cast<int>(keyframes_.size()) - 1;
    PoseGraphEdge e;
    e.from = from;
    e.to = graph_.AddNode(graph_.pose(from) * geometry::Between(prev.front_end_pose, pose));
    e.measurement = geometry::Between(prev.front_end_pose, pose);
    const double d = e.measurement.translation().norm();
    const double a = std::abs(geometry::NormalizeAngle(e.measurement.theta));
    const double st = options_.odometry_sigma_m + options_.odometry_sigma_per_m * d;
    const double sr = options_.odometry_sigma_rad + options_.odometry_sigma_rad_per_rad * a;
    // The front end's covariance is in the map frame: rotate it into the edge's (from's) frame.
    Eigen::Matrix3d front = covariance.allFinite() ? covariance : Eigen::Matrix3d::Zero();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    r.topLeftCorner<2, 2>() = prev.front_end_pose.rotation().transpose();
    front = r * front * r.transpose();
    for (int i = 0; i < 3; ++i) {
      const double cap = i < 2 ? options_.max_front_end_variance_m2 : options_.max_front_end_variance_m2 * 0.1;
      if (front(i, i) > cap) front.row(i) *= std::sqrt(cap / front(i, i)), front.col(i) *= std::sqrt(cap / front(i, i));
    }
    const Eigen::Matrix3d cov = Diagonal(st * st, st * st, sr * sr) + front;
    e.information = cov.inverse();
    e.information = 0.5 * (e.information + e.information.transpose());
    graph_.AddEdge(e);
  }
  keyframes_.push_back(std::move(kf));
  ++stats_.keyframes;
}

bool LoopCloser::Agrees(const Pose2& a, const Pose2& b) const {
  const Pose2 d = geometry::Between(a, b);
  return std::hypot(d.x, d.y) <= options_.consistency_m &&
         std::abs(geometry::NormalizeAngle(d.theta)) <= options_.consistency_rad;
}

bool LoopCloser::SearchClosures(int k) {
  const Keyframe& cur = keyframes_[k];
  const Pose2 guess = graph_.pose(k);
  // Candidates nearest first, one per neighbourhood.
  std::vector<std::pair<double, int>> near;
  for (int c = 0; c + options_.exclude_recent_keyframes < k; ++c) {
    const double travel = cur.travelled_m - keyframes_[c].travelled_m;
    if (travel < options_.min_travel_m) continue;
    const double radius = std::min(options_.max_search_radius_m,
                                   options_.search_radius_m + options_.search_radius_per_m * (travel - options_.min_travel_m));
    const double dist = (graph_.pose(c).translation() - guess.translation()).norm();
    if (dist <= radius) near.push_back({dist, c});
  }
  std::sort(near.begin(), near.end());
  std::vector<int> chosen;
  for (const auto& [dist, c] : near) {
    if (static_cast<int>(chosen.size()) >= options_.max_candidates) break;
    bool separate = true;
    for (int o : chosen) separate = separate && std::abs(o - c) > options_.neighbourhood_keyframes;
    if (separate) chosen.push_back(c);
  }
  const ScanMatcher matcher(VerificationMatcher(options_));
  std::vector<Verified> found;
  for (int c : chosen) {
    ++stats_.candidates_tested;
    MultiResolutionGrid local(LocalMapOptions(options_.local_map));
    const int lo = std::max(0, c - options_.neighbourhood_keyframes);
    const int hi = std::min(k - options_.exclude_recent_keyframes - 1, c + options_.neighbourhood_keyframes);
    for (int i = lo; i <= hi; ++i)
      if (!keyframes_[i].points.empty()) local.Integrate(graph_.pose(i), keyframes_[i].ray_origin, keyframes_[i].points);
    const ScanMatch m = matcher.Match(local, cur.points, guess);
    if (m.degenerate || m.poor || m.score < options_.min_score || !m.pose.IsFinite()) continue;
    int overlap = 0;
    for (const auto& p : cur.points) overlap += local.level(std::min(1, local.num_levels() - 1)).ObservedAt(m.pose * p);
    if (overlap < options_.min_overlap * static_cast<double>(cur.points.size())) continue;
    ++stats_.matches_verified;
    Verified v;
    v.keyframe = k;
    v.edge.from = c;
    v.edge.to = k;
    v.edge.measurement = geometry::Between(graph_.pose(c), m.pose);
    v.edge.loop = true;
    const double sm = options_.loop_sigma_m, sr = options_.loop_sigma_rad;
    v.edge.information = Diagonal(1 / (sm * sm), 1 / (sm * sm), 1 / (sr * sr));
    v.correction = m.pose * guess.Inverse();
    v.local = geometry::Between(guess, m.pose);
    found.push_back(v);
  }
  // Consistency: with the graph (the correction is small) or with a recent verified match.
  recent_.erase(std::remove_if(recent_.begin(), recent_.end(),
                               [&](const Verified& v) { return v.keyframe < k - options_.consistency_keyframes; }),
                recent_.end());
  const auto Small = [&](const Pose2& c) {
    return std::hypot(c.x, c.y) <= options_.optimise_correction_m &&
           std::abs(geometry::NormalizeAngle(c.theta)) <= options_.optimise_correction_rad;
  };
  for (const auto& v : found) {
    bool ok = Agrees(v.local, Pose2());
    for (auto it = recent_.begin(); it != recent_.end();) {
      if (Agrees(v.correction, it->correction)) {
        graph_.AddEdge(it->edge);
        ++stats_.closures_added;
        ++closures_since_optimisation_;
        large_correction_ = large_correction_ || !Small(it->local);
        it = recent_.erase(it);
        ok = true;
      } else {
        ++it;
      }
    }
    if (ok) {
      graph_.AddEdge(v.edge);
      ++stats_.closures_added;
      ++closures_since_optimisation_;
      large_correction_ = large_correction_ || !Small(v.local);
    } else {
      recent_.push_back(v);
    }
  }
  const double gap = std::max<double>(options_.min_keyframes_between_optimisations,
                                      options_.min_graph_fraction_between_optimisations * k);
  return (large_correction_ || closures_since_optimisation_ >= options_.optimise_every_closures) &&
         k - last_optimised_keyframe_ >= gap;
}

void LoopCloser::Finish() {
  graph_.ReactivateLoops();  // rejections made on the way were judged on a partial graph
  OptimiseGraph(-1);
}

void LoopCloser::OptimiseGraph(int max_iterations) {
  large_correction_ = false;
  closures_since_optimisation_ = 0;
  last_optimised_keyframe_ = static_cast<int>(keyframes_.size()) - 1;
  const PoseGraphSummary s = graph_.Optimize(max_iterations);
  ++stats_.optimisations;
  stats_.graph_iterations += s.iterations;
  stats_.closures_rejected = s.loops_rejected;
}

Pose2 LoopCloser::Corrected(int scan) const {
  assert(scan >= 0 && scan < static_cast<int>(scan_front_end_.size()));
  const int k = scan_keyframe_[scan];
  const Pose2 p = graph_.pose(k) * geometry::Between(keyframes_[k].front_end_pose, scan_front_end_[scan]);
  return {p.x, p.y, geometry::NormalizeAngle(p.theta)};
}

std::vector<Pose2> LoopCloser::CorrectedPoses() const {
  std::vector<Pose2> out;
  out.reserve(scan_front_end_.size());
  for (int i = 0; i < static_cast<int>(scan_front_end_.size()); ++i) out.push_back(Corrected(i));
  return out;
}

}  // namespace sonarfleet::slam
