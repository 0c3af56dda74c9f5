#include "core/grid/distance_field.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace sonarfleet::grid {

DistanceField::DistanceField(const OccupancyGrid& grid, const DistanceFieldOptions& options)
    : geometry_(grid.geometry()) {
  const int w = geometry_.width, h = geometry_.height;
  // distanceTransform measures the distance to the nearest ZERO pixel.
  cv::Mat free_mask(h, w, CV_8U);
  for (int cy = 0; cy < h; ++cy) {
    auto* row = free_mask.ptr<uint8_t>(cy);
    for (int cx = 0; cx < w; ++cx) {
      const CellState s = grid.State(cx, cy);
      const bool obstacle =
          s == CellState::kOccupied || (options.unknown_is_occupied && s == CellState::kUnknown);
      row[cx] = obstacle ? 0 : 255;
    }
  }
  if (cv::countNonZero(free_mask) == w * h) {
    // No obstacle at all: OpenCV would return a huge value; clamp explicitly.
    distance_m_ = cv::Mat(h, w, CV_32F, cv::Scalar(static_cast<float>(options.max_distance_m)));
    return;
  }
  cv::distanceTransform(free_mask, distance_m_, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance_m_ *= geometry_.resolution_m;
  cv::min(distance_m_, options.max_distance_m, distance_m_);
}

double DistanceField::At(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = geometry_.WorldToGrid(p);
  if (!(q.x() >= 0 && q.y() >= 0 && q.x() < geometry_.width && q.y() < geometry_.height)) return 0.0;
  // Interpolate between the centres of the four cells around q.
  const double gx = q.x() - 0.5, gy = q.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(gx));
  const int y0 = static_cast<int>(std::floor(gy));
  const double fx = gx - x0, fy = gy - y0;
  // Clamp the stencil to the grid so the border cells interpolate to themselves.
  const int xa = std::max(x0, 0), xb = std::min(x0 + 1, geometry_.width - 1);
  const int ya = std::max(y0, 0), yb = std::min(y0 + 1, geometry_.height - 1);
  const float* row_a = distance_m_.ptr<float>(ya);
  const float* row_b = distance_m_.ptr<float>(yb);
  return (1 - fy) * ((1 - fx) * row_a[xa] + fx * row_a[xb]) + fy * ((1 - fx) * row_b[xa] + fx * row_b[xb]);
}

Eigen::Vector2d DistanceField::Gradient(const Eigen::Vector2d& p) const {
  const double h = geometry_.resolution_m;
  const Eigen::Vector2d ex = geometry_.origin.rotation().col(0) * h;
  const Eigen::Vector2d ey = geometry_.origin.rotation().col(1) * h;
  const double gx = (At(p + ex) - At(p - ex)) / (2 * h);
  const double gy = (At(p + ey) - At(p - ey)) / (2 * h);
  // Along the grid axes; rotate into the map frame.
  Eigen::Vector2d g = geometry_.origin.rotation() * Eigen::Vector2d(gx, gy);
  if (!std::isfinite(g.x()) || !std::isfinite(g.y())) return Eigen::Vector2d::Zero();
  return g;
}

}  // namespace sonarfleet::grid
