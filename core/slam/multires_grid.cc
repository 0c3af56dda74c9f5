#include "core/slam/multires_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace sonarfleet::slam {

GridLevel::GridLevel(double resolution_m, const MultiResolutionGridOptions& options)
    : resolution_m_(resolution_m), options_(options) {
  assert(resolution_m > 0);
}

float GridLevel::ProbabilityAt(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = (p - origin_m_) / resolution_m_;
  return Probability(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())));
}

// Hector eq. (6)-(7): bilinear interpolation of the four cell centres around p.
double GridLevel::Value(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  const Eigen::Vector2d g = WorldToGrid(p);
  const double fx = std::floor(g.x()), fy = std::floor(g.y());
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const double ax = g.x() - fx, ay = g.y() - fy;
  double m00, m10, m01, m11;
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < width_ && y0 + 1 < height_) {
    const float* row0 = &probability_[static_cast<size_t>(y0) * width_ + x0];
    const float* row1 = row0 + width_;
    m00 = row0[0], m10 = row0[1], m01 = row1[0], m11 = row1[1];
  } else {
    m00 = Probability(x0, y0), m10 = Probability(x0 + 1, y0);
    m01 = Probability(x0, y0 + 1), m11 = Probability(x0 + 1, y0 + 1);
  }
  if (gradient != nullptr) {
    gradient->x() = (ay * (m11 - m01) + (1 - ay) * (m10 - m00)) / resolution_m_;
    gradient->y() = (ax * (m11 - m10) + (1 - ax) * (m01 - m00)) / resolution_m_;
  }
  return ay * (ax * m11 + (1 - ax) * m01) + (1 - ay) * (ax * m10 + (1 - ax) * m00);
}

bool GridLevel::ObservedAt(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = (p - origin_m_) / resolution_m_;
  return Observed(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())));
}

bool GridLevel::EnsureContains(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const double r = resolution_m_;
  const Eigen::Vector2d top = origin_m_ + Eigen::Vector2d(width_, height_) * r;
  if (width_ > 0 && lo.x() >= origin_m_.x() + r && lo.y() >= origin_m_.y() + r && hi.x() < top.x() - r &&
      hi.y() < top.y() - r)
    return true;
  // Geometric growth (a quarter of the current extent at least) keeps the copies amortised.
  const double margin = std::max({options_.growth_margin_m, 4 * r, 0.25 * std::max(width_, height_) * r});
  Eigen::Vector2d new_lo = lo.array() - margin, new_hi = hi.array() + margin;
  if (width_ > 0) {
    new_lo = new_lo.cwiseMin(origin_m_);
    new_hi = new_hi.cwiseMax(top);
  }
  // Keep the cell lattice: the new origin is the old one moved by whole cells.
  const Eigen::Vector2d anchor = width_ > 0 ? origin_m_ : Eigen::Vector2d(std::floor(lo.x() / r) * r,
                                                                          std::floor(lo.y() / r) * r);
  const int shift_x = static_cast<int>(std::ceil((anchor.x() - new_lo.x()) / r));
  const int shift_y = static_cast<int>(std::ceil((anchor.y() - new_lo.y()) / r));
  const Eigen::Vector2d origin = anchor - Eigen::Vector2d(shift_x, shift_y) * r;
  if (new_hi.x() - origin.x() > options_.max_extent_m || new_hi.y() - origin.y() > options_.max_extent_m)
    return false;
  const int w = static_cast<int>(std::ceil((new_hi.x() - origin.x()) / r)) + 1;
  const int h = static_cast<int>(std::ceil((new_hi.y() - origin.y()) / r)) + 1;
  std::vector<float> lo_odds(static_cast<size_t>(w) * h, 0.f), prob(lo_odds.size(), 0.5f);
  std::vector<uint32_t> marks(lo_odds.size(), 0);
  for (int y = 0; y < height_; ++y) {
    const size_t src = static_cast<size_t>(y) * width_;
    const size_t dst = static_cast<size_t>(y + shift_y) * w + shift_x;
    std::copy_n(&log_odds_[src], width_, &lo_odds[dst]);
    std::copy_n(&probability_[src], width_, &prob[dst]);
    std::copy_n(&marks_[src], width_, &marks[dst]);
  }
  origin_m_ = origin;
  width_ = w;
  height_ = h;
  log_odds_.swap(lo_odds);
  probability_.swap(prob);
  marks_.swap(marks);
  return true;
}

void GridLevel::Apply(int cx, int cy, float delta, uint32_t mark) {
  const size_t i = static_cast<size_t>(cy) * width_ + cx;
  // Once per scan per cell; an occupied mark (odd) is never overwritten by a free one.
  if (marks_[i] >= (mark & ~1u)) {
    if (marks_[i] == mark || (marks_[i] & 1u)) return;
    log_odds_[i] -= options_.log_odds_free;  // free earlier in this scan, now occupied: undo
  }
  marks_[i] = mark;
  log_odds_[i] = std::clamp(log_odds_[i] + delta, options_.log_odds_min, options_.log_odds_max);
  probability_[i] = static_cast<float>(1.0 / (1.0 + std::exp(-static_cast<double>(log_odds_[i]))));
  ++cells_updated_;
}

bool GridLevel::Integrate(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& endpoints) {
  if (endpoints.empty()) return true;
  Eigen::Vector2d lo = origin, hi = origin;
  for (const auto& p : endpoints) {
    if (!p.allFinite()) return false;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!origin.allFinite() || !EnsureContains(lo, hi)) return false;
  ++stamp_;
  const uint32_t free_mark = 2 * stamp_, occupied_mark = 2 * stamp_ + 1;
  const Eigen::Vector2d g0 = (origin - origin_m_) / resolution_m_;
  const int x0 = static_cast<int>(std::floor(g0.x())), y0 = static_cast<int>(std::floor(g0.y()));
  for (const auto& p : endpoints) {
    const Eigen::Vector2d g1 = (p - origin_m_) / resolution_m_;
    const int x1 = static_cast<int>(std::floor(g1.x())), y1 = static_cast<int>(std::floor(g1.y()));
    // Bresenham from the laser cell to the cell before the endpoint.
    int x = x0, y = y0;
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    while (x != x1 || y != y1) {
      Apply(x, y, options_.log_odds_free, free_mark);
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x += sx;
      if (e2 <= dx) err += dx, y += sy;
    }
  }
  for (const auto& p : endpoints) {
    const Eigen::Vector2d g1 = (p - origin_m_) / resolution_m_;
    Apply(static_cast<int>(std::floor(g1.x())), static_cast<int>(std::floor(g1.y())), options_.log_odds_occupied,
          occupied_mark);
  }
  return true;
}

MultiResolutionGrid::MultiResolutionGrid(const MultiResolutionGridOptions& options) : options_(options) {
  assert(options.num_levels >= 1 && options.finest_resolution_m > 0);
  for (int k = 0; k < options.num_levels; ++k)
    levels_.emplace_back(options.finest_resolution_m * std::pow(2.0, k), options);
}

bool MultiResolutionGrid::Integrate(const geometry::Pose2& pose, const Eigen::Vector2d& ray_origin,
                                    const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> world(points.size());
  for (size_t i = 0; i < points.size(); ++i) world[i] = pose * points[i];
  const Eigen::Vector2d origin = pose * ray_origin;
  // The coarsest level holds the same extent in the fewest cells; the limit is in metres, so
  // when one level refuses, all do (checked on the finest, integrated first).
  if (!levels_[0].Integrate(origin, world)) {
    ++num_refused_;
    return false;
  }
  for (size_t k = 1; k < levels_.size(); ++k) levels_[k].Integrate(origin, world);
  ++num_integrated_;
  return true;
}

}  // namespace sonarfleet::slam
