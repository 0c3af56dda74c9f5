#include "core/calibration/wall_refinement.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

namespace {

// Distance from q to the segment of a wall.
double SegmentDistance(const Line2& w, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = w.b - w.a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((q - w.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (w.a + t * d - q).norm();
}

// Nearest of the `candidates` walls to q within the gate and inside its extent (+ margin);
// nullptr if none.
const Line2* NearestWall(const std::vector<Line2>& walls, const std::vector<int>& candidates, const Eigen::Vector2d& q,
                         const WallRefinementOptions& o) {
  const Line2* best = nullptr;
  double best_d = o.max_point_distance_m;
  for (const int index : candidates) {
    const Line2& w = walls[index];
    const double dist = std::abs(w.normal.dot(q) - w.offset_m);
    if (dist > best_d) continue;
    const Eigen::Vector2d dir = w.b - w.a;
    const double len = dir.norm();
    if (len < 1e-9) continue;
    const double s = (q - w.a).dot(dir) / len;
    if (s < -o.extent_margin_m || s > len + o.extent_margin_m) continue;
    best = &w;
    best_d = dist;
  }
  return best;
}

}  // namespace

std::vector<geometry::StampedPose> RefineTrajectoryOnWalls(const std::vector<sensors::LaserScan>& scans,
                                               const std::vector<geometry::StampedPose>& trajectory,
                                               const WallRefinementOptions& o, WallRefinementStats* stats) {
  WallRefinementStats st;
  std::vector<geometry::StampedPose> out = trajectory;
  if (trajectory.empty()) {
    if (stats != nullptr) *stats = st;
    return out;
  }
  // Work in the frame of the first pose: inside the room, so no wall passes near the
  // origin, where a line's normal (pointing away from the origin) would flip with noise.
  const geometry::Pose2 anchor = trajectory.front().pose;
  const geometry::Pose2 anchor_inv = anchor.Inverse();
  struct Item {
    size_t pose_index;
    std::vector<Eigen::Vector2d> points;  // base frame
    std::vector<Line2> lines;             // base frame
    geometry::Pose2 input, pose;          // anchor frame
    double reach_m = 0.0;                 // farthest point from the base
  };
  std::vector<Item> items;
  for (const auto& scan : scans) {
    const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), scan.utime,
                                     [](const geometry::StampedPose& p, int64_t t) { return p.utime < t; });
    if (it == trajectory.end() || it->utime != scan.utime) continue;
    Item item;
    item.pose_index = static_cast<size_t>(it - trajectory.begin());
    const std::vector<Eigen::Vector2d> laser_points = ScanPoints(scan);
    for (const Line2& l : ExtractLines(laser_points, o.lines)) item.lines.push_back(TransformLine(l, scan.mount));
    for (size_t i = 0; i < laser_points.size(); i += static_cast<size_t>(std::max(1, o.point_stride)))
      item.points.push_back(scan.mount * laser_points[i]);
    for (const auto& p : item.points) item.reach_m = std::max(item.reach_m, p.norm());
    item.input = item.pose = anchor_inv * it->pose;
    items.push_back(std::move(item));
  }
  st.scans = static_cast<int>(items.size());
  const double wp = 1.0 / (o.point_sigma_m * o.point_sigma_m);
  const Eigen::Matrix3d prior_info =
      Eigen::Vector3d(1.0 / (o.prior_sigma_m * o.prior_sigma_m), 1.0 / (o.prior_sigma_m * o.prior_sigma_m),
                      1.0 / (o.prior_sigma_rad * o.prior_sigma_rad))
          .asDiagonal();
  // Walls from the input poses, then joint Gauss-Newton on every pose and every wall
  // (n = (cos phi, sin phi), offset d): r = n . (R p + t) - d per associated point, plus a
  // weak prior of each pose to its input (which also fixes the gauge). The poses are
  // eliminated per scan (Schur complement), leaving a 2W x 2W system for the walls; the
  // scale error is removed in a few iterations instead of a fraction per alternation.
  std::vector<std::vector<Line2>> world_lines;
  world_lines.reserve(items.size());
  for (const Item& item : items) {
    world_lines.emplace_back();
    for (const Line2& l : item.lines) world_lines.back().push_back(TransformLine(l, item.pose));
  }
  std::vector<Line2> walls = FuseWalls(world_lines, o.walls);
  st.walls = static_cast<int>(walls.size());
  const int nw = static_cast<int>(walls.size());
  std::vector<double> phi(nw), off(nw);
  for (int w = 0; w < nw; ++w) {
    phi[w] = std::atan2(walls[w].normal.y(), walls[w].normal.x());
    off[w] = walls[w].offset_m;
  }
  for (int round = 0; round < o.rounds && nw > 0; ++round) {
    for (int w = 0; w < nw; ++w) {
      walls[w].normal = Eigen::Vector2d(std::cos(phi[w]), std::sin(phi[w]));
      walls[w].offset_m = off[w];
    }
    // Associations at the current estimate, among the walls within the scan's reach (a
    // building has hundreds of walls, a scan sees a few).
    std::vector<std::vector<std::pair<int, int>>> assoc(items.size());  // (point, wall)
    for (size_t i = 0; i < items.size(); ++i) {
      std::vector<int> near;
      for (int w = 0; w < nw; ++w)
        if (SegmentDistance(walls[w], items[i].pose.translation()) <= items[i].reach_m + o.extent_margin_m)
          near.push_back(w);
      for (size_t j = 0; j < items[i].points.size(); ++j) {
        const Line2* w = NearestWall(walls, near, items[i].pose * items[i].points[j], o);
        if (w != nullptr) assoc[i].emplace_back(static_cast<int>(j), static_cast<int>(w - walls.data()));
      }
    }
    for (int it = 0; it < o.iterations; ++it) {
      Eigen::MatrixXd s_ww = Eigen::MatrixXd::Zero(2 * nw, 2 * nw);
      Eigen::VectorXd g_w = Eigen::VectorXd::Zero(2 * nw);
      // Per scan: its pose block and its coupling to the (few) walls it sees, compactly.
      struct Block {
        Eigen::Matrix3d hpp;
        Eigen::Vector3d gp;
        std::vector<int> walls;  // wall indices seen, in the column order of hpw
        Eigen::MatrixXd hpw;     // 3 x 2 * walls.size()
        bool used = false;
      };
      std::vector<Block> blocks(items.size());
      for (size_t i = 0; i < items.size(); ++i) {
        Block& bl = blocks[i];
        bl.used = static_cast<int>(assoc[i].size()) >= o.min_points;
        if (!bl.used) continue;
        const Item& item = items[i];
        for (const auto& [j, w] : assoc[i])
          if (std::find(bl.walls.begin(), bl.walls.end(), w) == bl.walls.end()) bl.walls.push_back(w);
        bl.hpp = prior_info;
        bl.gp = prior_info * Eigen::Vector3d(item.pose.x - item.input.x, item.pose.y - item.input.y,
                                             geometry::NormalizeAngle(item.pose.theta - item.input.theta));
        bl.hpw = Eigen::MatrixXd::Zero(3, 2 * bl.walls.size());
        const double c = std::cos(item.pose.theta), s = std::sin(item.pose.theta);
        for (const auto& [j, w] : assoc[i]) {
          const int col = 2 * static_cast<int>(std::find(bl.walls.begin(), bl.walls.end(), w) - bl.walls.begin());
          const Eigen::Vector2d& p = item.points[j];
          const Eigen::Vector2d q = item.pose * p;
          const Eigen::Vector2d n(std::cos(phi[w]), std::sin(phi[w]));
          const double r = n.dot(q) - off[w];
          const Eigen::Vector3d jp(n.x(), n.y(), n.dot(Eigen::Vector2d(-s * p.x() - c * p.y(), c * p.x() - s * p.y())));
          const Eigen::Vector2d jw(Eigen::Vector2d(-n.y(), n.x()).dot(q), -1.0);
          bl.hpp += wp * jp * jp.transpose();
          bl.gp += wp * jp * r;
          bl.hpw.block<3, 2>(0, col) += wp * jp * jw.transpose();
          s_ww.block<2, 2>(2 * w, 2 * w) += wp * jw * jw.transpose();
          g_w.segment<2>(2 * w) += wp * jw * r;
        }
        const Eigen::Matrix3d inv = bl.hpp.inverse();
        const Eigen::MatrixXd reduce = bl.hpw.transpose() * inv;  // 2m x 3
        const Eigen::MatrixXd s_local = reduce * bl.hpw;
        const Eigen::VectorXd g_local = reduce * bl.gp;
        for (size_t a = 0; a < bl.walls.size(); ++a) {
          g_w.segment<2>(2 * bl.walls[a]) -= g_local.segment<2>(2 * a);
          for (size_t b = 0; b < bl.walls.size(); ++b)
            s_ww.block<2, 2>(2 * bl.walls[a], 2 * bl.walls[b]) -= s_local.block<2, 2>(2 * a, 2 * b);
        }
      }
      // A wall nothing is associated with stays where it is.
      for (int k = 0; k < 2 * nw; ++k) s_ww(k, k) += 1e-6;
      const Eigen::VectorXd dw = s_ww.ldlt().solve(-g_w);
      if (!dw.allFinite()) break;
      double max_step = 0.0;
      for (int w = 0; w < nw; ++w) {
        phi[w] += dw[2 * w];
        off[w] += dw[2 * w + 1];
      }
      for (size_t i = 0; i < items.size(); ++i) {
        if (!blocks[i].used) continue;
        Eigen::VectorXd dw_local(2 * blocks[i].walls.size());
        for (size_t a = 0; a < blocks[i].walls.size(); ++a) dw_local.segment<2>(2 * a) = dw.segment<2>(2 * blocks[i].walls[a]);
        const Eigen::Vector3d dp = blocks[i].hpp.ldlt().solve(-blocks[i].gp - blocks[i].hpw * dw_local);
        Item& item = items[i];
        item.pose = geometry::Pose2(item.pose.x + dp.x(), item.pose.y + dp.y(),
                                    geometry::NormalizeAngle(item.pose.theta + dp.z()));
        max_step = std::max(max_step, dp.head<2>().norm());
      }
      if (max_step < 1e-6 && dw.cwiseAbs().maxCoeff() < 1e-7) break;
    }
    st.refined = st.kept = 0;
    for (size_t i = 0; i < items.size(); ++i) {
      if (static_cast<int>(assoc[i].size()) >= o.min_points) {
        ++st.refined;
      } else {
        items[i].pose = items[i].input;
        ++st.kept;
      }
    }
  }
  double sum = 0.0;
  for (const Item& item : items) {
    sum += (item.pose.translation() - item.input.translation()).norm();
    out[item.pose_index].pose = anchor * item.pose;
    out[item.pose_index].pose.theta = geometry::NormalizeAngle(out[item.pose_index].pose.theta);
  }
  st.mean_correction_m = items.empty() ? 0.0 : sum / static_cast<double>(items.size());
  if (stats != nullptr) *stats = st;
  return out;
}

}  // namespace sonarfleet::calibration
