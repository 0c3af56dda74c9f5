#include "core/planning/costmap.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace sonarfleet::planning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Visits the cells a segment passes through in grid coordinates (Amanatides & Woo 1987),
// both side cells at an exact corner crossing (supercover), as visit(cx, cy, t0, t1) with
// the segment parameter interval inside the cell (empty for corner side cells). `visit`
// returns false to stop; returns false if it was stopped.
template <typename Visit>
bool VisitSupercover(const Eigen::Vector2d& g0, const Eigen::Vector2d& g1, Visit&& visit) {
  int cx = static_cast<int>(std::floor(g0.x())), cy = static_cast<int>(std::floor(g0.y()));
  const int ex = static_cast<int>(std::floor(g1.x())), ey = static_cast<int>(std::floor(g1.y()));
  const double dx = g1.x() - g0.x(), dy = g1.y() - g0.y();
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0), sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  double t_max_x = sx > 0 ? (cx + 1 - g0.x()) / dx : (sx < 0 ? (g0.x() - cx) / -dx : kInf);
  double t_max_y = sy > 0 ? (cy + 1 - g0.y()) / dy : (sy < 0 ? (g0.y() - cy) / -dy : kInf);
  const double t_delta_x = sx != 0 ? 1.0 / std::abs(dx) : kInf;
  const double t_delta_y = sy != 0 ? 1.0 / std::abs(dy) : kInf;
  const int max_steps = std::abs(ex - cx) + std::abs(ey - cy) + 2;
  double t = 0.0;
  for (int i = 0; i <= max_steps; ++i) {
    const double t_next = std::min(std::min(t_max_x, t_max_y), 1.0);
    if (!visit(cx, cy, t, t_next)) return false;
    if ((cx == ex && cy == ey) || t_next >= 1.0) break;
    t = t_next;
    if (t_max_x < t_max_y) {
      cx += sx;
      t_max_x += t_delta_x;
    } else if (t_max_y < t_max_x) {
      cy += sy;
      t_max_y += t_delta_y;
    } else {
      // Exactly through a corner: the two side cells count as touched.
      if (!visit(cx + sx, cy, t, t) || !visit(cx, cy + sy, t, t)) return false;
      cx += sx;
      cy += sy;
      t_max_x += t_delta_x;
      t_max_y += t_delta_y;
    }
  }
  return true;
}

}  // namespace

CostUnits Costmap::OctileCost(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  const CostUnits lo = static_cast<CostUnits>(std::min(dx, dy)), hi = static_cast<CostUnits>(std::max(dx, dy));
  return (hi - lo) * kUnitsPerCell + lo * DiagonalCost(kUnitsPerCell / 2, kUnitsPerCell / 2);
}

Costmap::Costmap(const grid::OccupancyGrid& grid, const CostmapOptions& options)
    : geometry_(grid.geometry()), options_(options) {
  assert(options.robot_radius_m >= 0 && options.safety_margin_m >= 0);
  assert(options.cost_scale >= 0 && options.cost_scale <= 200 && options.cost_decay_per_m >= 0);
  const int w = geometry_.width, h = geometry_.height;
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = options.unknown_is_lethal;
  distance_ = grid::DistanceField(grid, df);

  const double r_inscribed = inscribed_radius_m();
  stride_ = w + 2;
  class_.assign(static_cast<size_t>(w) * h, CellClass::kLethal);
  cost_.assign(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  node_units_.assign(static_cast<size_t>(stride_) * (h + 2), 0);
  for (int cy = 0; cy < h; ++cy) {
    for (int cx = 0; cx < w; ++cx) {
      const grid::CellState s = grid.State(cx, cy);
      const bool lethal =
          s == grid::CellState::kOccupied || (options.unknown_is_lethal && s == grid::CellState::kUnknown);
      const int i = geometry_.Index(cx, cy);
      if (lethal) continue;
      const double d = distance_.AtCell(cx, cy);
      if (d <= r_inscribed) {
        class_[i] = CellClass::kInscribed;
        continue;
      }
      // ROS costmap_2d inflation: cost = scale * exp(-k (d - r_inscribed)) inside the inflation radius.
      const double cost =
          d >= options.inflation_radius_m ? 0.0 : options.cost_scale * std::exp(-options.cost_decay_per_m * (d - r_inscribed));
      class_[i] = CellClass::kFree;
      cost_[i] = static_cast<float>(cost);
      const long units = std::lround(kUnitsPerCell / 2 * (1.0 + cost));
      node_units_[Node(cx, cy)] = static_cast<uint16_t>(std::clamp<long>(units, 1, 0xFFFF));
      ++num_traversable_;
    }
  }
  for (int m = 0; m < kNumMoves; ++m) move_offset_[m] = kMoveDy[m] * stride_ + kMoveDx[m];
  LabelComponents();
}

void Costmap::LabelComponents() {
  component_.assign(node_units_.size(), -1);
  component_size_.clear();
  std::vector<int> stack;
  const int n = num_nodes();
  for (int seed = 0; seed < n; ++seed) {
    if (node_units_[seed] == 0 || component_[seed] >= 0) continue;
    const int label = static_cast<int>(component_size_.size());
    int size = 0;
    component_[seed] = label;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int node = stack.back();
      stack.pop_back();
      ++size;
      for (int m = 0; m < kNumMoves; ++m) {
        if (MoveCost(node, m) == kUnreachable) continue;
        const int to = node + move_offset_[m];
        if (component_[to] >= 0) continue;
        component_[to] = label;
        stack.push_back(to);
      }
    }
    component_size_.push_back(size);
  }
}

CellClass Costmap::Class(int cx, int cy) const {
  return geometry_.Contains(cx, cy) ? class_[geometry_.Index(cx, cy)] : CellClass::kLethal;
}

double Costmap::Cost(int cx, int cy) const {
  return geometry_.Contains(cx, cy) ? static_cast<double>(cost_[geometry_.Index(cx, cy)]) : kInf;
}

double Costmap::ClearanceWithGradient(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  *gradient = Eigen::Vector2d::Zero();
  const Eigen::Vector2d q = geometry_.WorldToGrid(p);
  if (!(q.x() >= 0 && q.y() >= 0 && q.x() < geometry_.width && q.y() < geometry_.height)) return 0.0;
  // The stencil of grid::DistanceField::At: the four cell centres around q, clamped.
  const double gx = q.x() - 0.5, gy = q.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
  const double fx = gx - x0, fy = gy - y0;
  const int xa = std::max(x0, 0), xb = std::min(x0 + 1, geometry_.width - 1);
  const int ya = std::max(y0, 0), yb = std::min(y0 + 1, geometry_.height - 1);
  const cv::Mat& d = distance_.image();
  const double a = d.at<float>(ya, xa), b = d.at<float>(ya, xb), c = d.at<float>(yb, xa), e = d.at<float>(yb, xb);
  const double bottom = (1 - fx) * a + fx * b, top = (1 - fx) * c + fx * e;
  const double dfx = xa == xb ? 0.0 : (1 - fy) * (b - a) + fy * (e - c);
  const double dfy = ya == yb ? 0.0 : top - bottom;
  *gradient = geometry_.origin.rotation() * Eigen::Vector2d(dfx, dfy) / geometry_.resolution_m;
  return (1 - fy) * bottom + fy * top;
}

bool Costmap::SegmentIsTraversable(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  return VisitSupercover(geometry_.WorldToGrid(a), geometry_.WorldToGrid(b),
                         [this](int cx, int cy, double, double) { return IsTraversable(cx, cy); });
}

bool Costmap::SegmentAvoidsLethal(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  return VisitSupercover(geometry_.WorldToGrid(a), geometry_.WorldToGrid(b),
                         [this](int cx, int cy, double, double) { return Class(cx, cy) != CellClass::kLethal; });
}

double Costmap::SegmentCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  if (!a.allFinite() || !b.allFinite()) return kInf;
  // Exact line integral of (1 + cost) over the cells the segment crosses.
  double integral = 0.0;  // in units of the segment parameter t
  const bool free = VisitSupercover(geometry_.WorldToGrid(a), geometry_.WorldToGrid(b),
                                    [this, &integral](int cx, int cy, double t0, double t1) {
                                      if (!IsTraversable(cx, cy)) return false;
                                      integral += (t1 - t0) * (1.0 + cost_[geometry_.Index(cx, cy)]);
                                      return true;
                                    });
  return free ? integral * (b - a).norm() : kInf;
}

size_t Costmap::memory_bytes() const {
  return class_.size() * sizeof(CellClass) + cost_.size() * sizeof(float) +
         node_units_.size() * sizeof(uint16_t) + component_.size() * sizeof(int32_t) +
         static_cast<size_t>(distance_.image().total() * distance_.image().elemSize());
}

}  // namespace sonarfleet::planning
