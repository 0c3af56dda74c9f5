#include "core/mapping/navigation_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <opencv2/imgproc.hpp>

namespace sonarfleet::mapping {

namespace {

// One byte per cell (255 where `pred`), row cy = image row cy.
template <typename Pred>
cv::Mat Mask(const grid::GridGeometry& g, Pred pred) {
  cv::Mat m(g.height, g.width, CV_8U, cv::Scalar(0));
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
      if (pred(cx, cy)) m.at<uint8_t>(cy, cx) = 255;
  return m;
}

cv::Mat Dilate(const cv::Mat& m, int cells) {
  if (cells <= 0) return m.clone();
  cv::Mat out;
  cv::dilate(m, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * cells + 1, 2 * cells + 1)));
  return out;
}

// Whether cell (cx, cy) lies in an opening of the laser's walls (NavigationMapOptions::
// max_opening_m): along a row or a column, a wall within `max_cells` in total on both
// sides, each running on in line for `run_cells` beyond where it starts. A wall's laser
// cells are its faces (its inside is unknown), so "in line" means within `band` cells
// across the scan line: a doorway's jambs continue as the wall's two faces; the far wall
// of a corridor, met across, ends in its thickness.
bool InWallOpening(const cv::Mat& wall, int cx, int cy, int max_cells, int run_cells, int band) {
  auto wall_across = [&](int x, int y, int dx, int dy) {  // any wall cell across the line at (x, y)
    for (int o = -band; o <= band; ++o) {
      const int u = x + o * dy, v = y + o * dx;
      if (u >= 0 && v >= 0 && u < wall.cols && v < wall.rows && wall.at<uint8_t>(v, u)) return true;
    }
    return false;
  };
  // Cells to the first wall in direction (dx, dy), when that wall runs on for run_cells; -1
  // when there is none within max_cells.
  auto wall_start = [&](int dx, int dy) {
    for (int k = 1; k <= max_cells; ++k) {
      if (!wall_across(cx + k * dx, cy + k * dy, dx, dy)) continue;
      for (int j = 1; j <= run_cells; ++j)
        if (!wall_across(cx + (k + j) * dx, cy + (k + j) * dy, dx, dy)) return -1;
      return k;
    }
    return -1;
  };
  for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
    const int a = wall_start(dx, dy), b = wall_start(-dx, -dy);
    if (a > 0 && b > 0 && a + b <= max_cells) return true;
  }
  return false;
}

}  // namespace

SonarMapperOptions NavigationSonarMapperOptions() {
  SonarMapperOptions o;
  o.arc_half_thickness_m = 0.03;
  o.arc_support_window_cells = 0;
  return o;
}

Result<NavigationMap> FinishNavigationMap(const grid::OccupancyGrid& sonar, const grid::OccupancyGrid& laser,
                                          const std::vector<Eigen::Vector2d>& path,
                                          const NavigationMapOptions& o) {
  const grid::GridGeometry& g = sonar.geometry();
  if (!(g == laser.geometry()))
    return Result<NavigationMap>::Failure("the sonar map (" + std::to_string(g.width) + " x " +
                                          std::to_string(g.height) + ") and the laser map (" +
                                          std::to_string(laser.width()) + " x " + std::to_string(laser.height()) +
                                          ") do not have the same geometry");
  const float occupied = sonar.options().log_odds_max, free_lo = sonar.options().log_odds_min;
  NavigationMap out{grid::OccupancyGrid(g, sonar.options()), {}};
  NavigationMapStats& st = out.stats;

  const cv::Mat laser_occ = Mask(g, [&](int x, int y) { return laser.IsOccupied(x, y); });
  const cv::Mat laser_near = Dilate(laser_occ, o.laser_explains_cells);
  cv::Mat swept(g.height, g.width, CV_8U, cv::Scalar(0));
  const int radius_px = std::max(0, static_cast<int>(std::floor(o.swept_radius_m / g.resolution_m)));
  for (size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector2d a = g.WorldToGrid(path[i]), b = g.WorldToGrid(path[i == 0 ? 0 : i - 1]);
    // Cell (cx, cy) covers [cx, cx + 1): its centre is at cx + 0.5 in grid units.
    cv::line(swept, cv::Point(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y()))),
             cv::Point(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y()))), cv::Scalar(255),
             2 * radius_px + 1);
  }

  // The laser's walls and free space; the sonar's where the laser saw nothing.
  cv::Mat sonar_only(g.height, g.width, CV_8U, cv::Scalar(0));
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const grid::CellState ls = laser.State(cx, cy), ss = sonar.State(cx, cy);
      if (ls == grid::CellState::kOccupied) {
        out.map.SetLogOdds(cx, cy, occupied);
        ++st.laser_occupied;
        continue;
      }
      if (ls == grid::CellState::kFree) out.map.SetLogOdds(cx, cy, free_lo);
      if (ss != grid::CellState::kOccupied) continue;
      if (laser_near.at<uint8_t>(cy, cx)) {
        ++st.sonar_explained;
      } else if (swept.at<uint8_t>(cy, cx)) {
        ++st.sonar_swept;
      } else {
        sonar_only.at<uint8_t>(cy, cx) = 255;
      }
    }

  // Table tops: a top stands on four legs, small laser blobs at the corners of a rectangle.
  // Leg rectangles that enclose no other leg and that the rig never drove into are the
  // candidates; the aisle between two desks is one too, so the tops are chosen as an exact
  // cover of the legs (each leg under one top), most constrained leg first (Knuth's
  // heuristic for exact cover), ties to the rectangle whose sides the sonar heard most.
  // A leg is one cell that free rays pass on every side: its cell often ends below the
  // occupied threshold, so any cell with more occupied than free evidence counts here.
  const cv::Mat laser_hit = Mask(g, [&](int x, int y) { return laser.LogOdds(x, y) > 0.f; });
  cv::Mat laser_labels, laser_stats, laser_centroids;
  const int num_blobs = cv::connectedComponentsWithStats(laser_hit, laser_labels, laser_stats, laser_centroids, 8, CV_32S);
  std::vector<cv::Point2d> legs;
  for (int b = 1; b < num_blobs; ++b)
    if (laser_stats.at<int>(b, cv::CC_STAT_AREA) <= o.max_leg_cells)
      legs.emplace_back(laser_centroids.at<double>(b, 0), laser_centroids.at<double>(b, 1));
  const cv::Mat heard_mask = Dilate(Mask(g, [&](int x, int y) { return sonar.IsOccupied(x, y); }), 2);
  const double min_side = o.min_table_side_m / g.resolution_m, max_side = o.max_table_side_m / g.resolution_m;
  const double snap = o.leg_snap_m / g.resolution_m;
  struct Top {
    std::array<int, 4> legs;              // in order around the rectangle; -1: not seen
    std::array<cv::Point2d, 4> corners;
    int seen = 4;                         // legs the laser saw
    double heard = 0.0;                   // fraction of its outline within two cells of a sonar obstacle
  };
  std::vector<Top> candidates;
  const auto cell = [](const cv::Point2d& p) { return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))); };
  // Every leg of a rectangle with its corner at b, and every leg inside it, is within the
  // longest diagonal of b.
  std::vector<std::vector<size_t>> near(legs.size());
  for (size_t i = 0; i < legs.size(); ++i)
    for (size_t j = 0; j < legs.size(); ++j)
      if (j != i && cv::norm(legs[i] - legs[j]) <= std::sqrt(2.0) * max_side + snap) near[i].push_back(j);
  for (size_t b = 0; b < legs.size(); ++b)
    for (size_t ia = 0; ia < near[b].size(); ++ia)
      for (size_t ic = ia + 1; ic < near[b].size(); ++ic) {
        const size_t a = near[b][ia], c = near[b][ic];
        const cv::Point2d u = legs[a] - legs[b], v = legs[c] - legs[b];
        const double lu = cv::norm(u), lv = cv::norm(v);
        if (lu < min_side || lu > max_side || lv < min_side || lv > max_side) continue;
        if (std::abs(u.dot(v)) > o.max_corner_cos * lu * lv) continue;
        const cv::Point2d p = legs[a] + v;
        size_t d = legs.size();
        for (size_t k : near[b])
          if (k != a && k != c && cv::norm(legs[k] - p) <= snap) d = k;
        // Each rectangle once: from the lower of its corners b, d. Without a fourth leg, from
        // the corner opposite the missing one, which only one (b, a < c) reaches.
        if (d < legs.size() ? b > d : !o.allow_missing_leg) continue;
        const cv::Point2d pd = d < legs.size() ? legs[d] : p;
        const std::vector<cv::Point2d> poly{legs[b], legs[a], pd, legs[c]};
        const std::vector<cv::Point2f> fpoly(poly.begin(), poly.end());
        bool ok = true;
        for (size_t k : near[b])
          if (k != a && k != c && k != d && cv::pointPolygonTest(fpoly, cv::Point2f(legs[k]), true) > -1.5) ok = false;
        if (!ok) continue;
        // The rig's body never went under it, and the sonar heard some of it.
        std::vector<cv::Point> ipoly;
        for (const auto& q : poly) ipoly.push_back(cell(q));
        const cv::Rect box = cv::boundingRect(ipoly) & cv::Rect(0, 0, g.width, g.height);
        if (box.empty()) continue;
        cv::Mat area(box.size(), CV_8U, cv::Scalar(0));
        std::vector<cv::Point> local;
        for (const cv::Point& q : ipoly) local.push_back(q - box.tl());
        cv::fillConvexPoly(area, local, cv::Scalar(255), cv::LINE_8);
        if (cv::countNonZero(area & swept(box)) > 0) continue;
        int samples = 0, heard = 0;
        for (int e = 0; e < 4; ++e)
          for (cv::LineIterator it(heard_mask, ipoly[static_cast<size_t>(e)], ipoly[static_cast<size_t>((e + 1) % 4)], 8); it.count > 0; --it.count, ++it) {
            ++samples;
            heard += heard_mask.at<uint8_t>(it.pos()) != 0;
          }
        const double f = samples ? static_cast<double>(heard) / samples : 0.0;
        if (f < o.min_heard_fraction) continue;
        const int dl = d < legs.size() ? static_cast<int>(d) : -1;
        candidates.push_back({{static_cast<int>(b), static_cast<int>(a), dl, static_cast<int>(c)},
                              {legs[b], legs[a], pd, legs[c]},
                              dl < 0 ? 3 : 4,
                              f});
      }
  std::vector<int> uses(legs.size(), 0);
  for (const Top& t : candidates)
    for (int l : t.legs)
      if (l >= 0) ++uses[static_cast<size_t>(l)];
  std::vector<bool> alive(candidates.size(), true), leg_used(legs.size(), false);
  cv::Mat outline(g.height, g.width, CV_8U, cv::Scalar(0)), inside(g.height, g.width, CV_8U, cv::Scalar(0));
  for (;;) {
    int best = -1, best_uses = 0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (!alive[i]) continue;
      int u = 1 << 30;
      for (int l : candidates[i].legs)
        if (l >= 0) u = std::min(u, uses[static_cast<size_t>(l)]);
      const Top& c = candidates[i];
      const Top* b = best < 0 ? nullptr : &candidates[static_cast<size_t>(best)];
      // Seen on four legs first, then the most constrained, then the best heard.
      if (!b || c.seen > b->seen || (c.seen == b->seen && (u < best_uses || (u == best_uses && c.heard > b->heard))))
        best = static_cast<int>(i), best_uses = u;
    }
    if (best < 0) break;
    const Top& t = candidates[static_cast<size_t>(best)];
    for (int l : t.legs)
      if (l >= 0) leg_used[static_cast<size_t>(l)] = true;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (!alive[i]) continue;
      bool clash = false;
      for (int l : candidates[i].legs) clash = clash || (l >= 0 && leg_used[static_cast<size_t>(l)]);
      if (!clash) continue;
      alive[i] = false;
      for (int l : candidates[i].legs)
        if (l >= 0) --uses[static_cast<size_t>(l)];
    }
    ++st.tables;
    // The outline runs along the legs' outer faces: the rectangle grown by half a leg.
    const cv::Point2d m = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
    std::vector<cv::Point> poly;
    for (const cv::Point2d& q : t.corners) {
      const cv::Point2d out_dir = q - m;
      poly.push_back(cell(q + cv::Point2d(out_dir.x > 0 ? 0.5 : -0.5, out_dir.y > 0 ? 0.5 : -0.5)));
    }
    cv::fillConvexPoly(inside, poly, cv::Scalar(255), cv::LINE_4);
    // 4-connected, so no ray slips through the outline diagonally.
    cv::polylines(outline, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(255), 1, cv::LINE_4);
  }
  // Sonar-only obstacles elsewhere (glass, furniture without legs): kept as heard, but
  // not in stray clusters and not where a table top already is.
  const cv::Mat tables = Dilate(inside, o.cluster_join_cells);
  cv::Mat labels;
  const int num_labels = cv::connectedComponents(Dilate(sonar_only, o.cluster_join_cells), labels, 8, CV_32S);
  std::vector<int> cluster_size(static_cast<size_t>(num_labels), 0), in_opening(static_cast<size_t>(num_labels), 0);
  const int max_opening = static_cast<int>(std::floor(o.max_opening_m / g.resolution_m));
  const int wall_run = static_cast<int>(std::ceil(o.opening_wall_m / g.resolution_m));
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
      if (sonar_only.at<uint8_t>(cy, cx) && !tables.at<uint8_t>(cy, cx)) {
        const size_t label = static_cast<size_t>(labels.at<int>(cy, cx));
        ++cluster_size[label];
        if (max_opening > 0 && InWallOpening(laser_occ, cx, cy, max_opening, wall_run, o.laser_explains_cells)) ++in_opening[label];
      }
  // A small cluster mostly in a wall's opening is glass across a doorway: kept.
  auto keep = [&](size_t label) {
    return cluster_size[label] >= o.min_cluster_cells || 2 * in_opening[label] > cluster_size[label];
  };
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      if (!sonar_only.at<uint8_t>(cy, cx)) continue;
      if (tables.at<uint8_t>(cy, cx)) {
        ++st.sonar_on_tables;
      } else if (const size_t label = static_cast<size_t>(labels.at<int>(cy, cx)); !keep(label)) {
        ++st.sonar_dropped;
      } else {
        if (cluster_size[label] < o.min_cluster_cells) ++st.sonar_in_openings;
        ++st.sonar_only;
        outline.at<uint8_t>(cy, cx) = 255;
      }
    }
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      if (outline.at<uint8_t>(cy, cx)) {
        out.map.SetLogOdds(cx, cy, occupied);
      } else if (inside.at<uint8_t>(cy, cx) && !laser_occ.at<uint8_t>(cy, cx)) {
        out.map.SetLogOdds(cx, cy, 0.f);  // under the top: nothing a sensor can see
      }
    }
  return out;
}

}  // namespace sonarfleet::mapping
