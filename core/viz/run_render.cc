#include "core/viz/run_render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace sonarfleet::viz {

const cv::Scalar kGoalColor(0, 150, 0);

cv::Scalar RobotColor(int i) {
  // Tableau-like palette, BGR.
  static const cv::Scalar kPalette[] = {
      {180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {34, 189, 188}, {207, 190, 23}, {127, 127, 127}};
  return kPalette[i % 10];
}

namespace {

class Canvas {
 public:
  Canvas(const grid::GridGeometry& g, double scale, int top) : g_(g), scale_(scale), top_(top) {}
  cv::Point ToPixel(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d c = g_.WorldToGrid(p);
    return {static_cast<int>(std::lround(c.x() * scale_)),
            top_ + static_cast<int>(std::lround((g_.height - c.y()) * scale_))};
  }
  int Length(double m) const { return std::max(1, static_cast<int>(std::lround(m / g_.resolution_m * scale_))); }

 private:
  grid::GridGeometry g_;
  double scale_;
  int top_;
};

cv::Mat MapImage(const grid::OccupancyGrid& map) {
  cv::Mat img(map.height(), map.width(), CV_8UC3);
  for (int cy = 0; cy < map.height(); ++cy) {
    auto* row = img.ptr<cv::Vec3b>(map.height() - 1 - cy);
    for (int cx = 0; cx < map.width(); ++cx) {
      switch (map.State(cx, cy)) {
        case grid::CellState::kOccupied: row[cx] = {40, 40, 40}; break;
        case grid::CellState::kFree: row[cx] = {255, 255, 255}; break;
        case grid::CellState::kUnknown: row[cx] = {200, 200, 200}; break;
      }
    }
  }
  return img;
}

cv::Scalar Lighter(const cv::Scalar& c, double f) {
  return {c[0] + (255 - c[0]) * f, c[1] + (255 - c[1]) * f, c[2] + (255 - c[2]) * f};
}

}  // namespace

cv::Mat RenderRun(const RenderInput& in, const RenderOptions& options) {
  const grid::OccupancyGrid& map = *in.map;
  const double scale = std::max(1.0, std::round(static_cast<double>(options.target_width_px) / map.width()));
  const int top = options.legend_height_px;
  cv::Mat base;
  cv::resize(MapImage(map), base, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::Mat img(base.rows + top, base.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  base.copyTo(img(cv::Rect(0, top, base.cols, base.rows)));
  Canvas canvas(map.geometry(), scale, top);

  for (const auto& s : in.tables)
    cv::line(img, canvas.ToPixel(s.a), canvas.ToPixel(s.b), cv::Scalar(60, 110, 160), 2, cv::LINE_AA);
  for (const auto& s : in.glass)
    cv::line(img, canvas.ToPixel(s.a), canvas.ToPixel(s.b), cv::Scalar(230, 200, 0), 3, cv::LINE_AA);

  for (size_t i = 0; i < in.robots.size(); ++i) {
    const RenderRobot& r = in.robots[i];
    const cv::Scalar echo_color = Lighter(RobotColor(static_cast<int>(i)), 0.35);
    for (const auto& e : r.echoes) cv::circle(img, canvas.ToPixel(e), 1, echo_color, cv::FILLED);
  }
  for (size_t i = 0; i < in.robots.size(); ++i) {
    const RenderRobot& r = in.robots[i];
    const cv::Scalar color = RobotColor(static_cast<int>(i));
    std::vector<cv::Point> line;
    for (const auto& p : r.trajectory) line.push_back(canvas.ToPixel(p.translation()));
    if (line.size() >= 2) cv::polylines(img, line, false, color, 2, cv::LINE_AA);
    if (!r.trajectory.empty()) {
      const auto& start = r.trajectory.front();
      const auto& end = r.trajectory.back();
      cv::circle(img, canvas.ToPixel(start.translation()), canvas.Length(r.radius_m), color, 1, cv::LINE_AA);
      cv::circle(img, canvas.ToPixel(end.translation()), canvas.Length(r.radius_m), color, cv::FILLED, cv::LINE_AA);
      const Eigen::Vector2d nose = end * Eigen::Vector2d(r.radius_m, 0.0);
      cv::line(img, canvas.ToPixel(end.translation()), canvas.ToPixel(nose), cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    }
    for (const auto& part : r.estimated) {
      std::vector<cv::Point> est;
      for (const auto& p : part) est.push_back(canvas.ToPixel(p));
      if (est.size() >= 2) cv::polylines(img, est, false, Lighter(color, 0.2), 1, cv::LINE_AA);
    }
    for (const auto& c : r.collisions) {
      const cv::Point p = canvas.ToPixel(c);
      cv::drawMarker(img, p, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 2);
    }
    for (const auto& g : r.goals) cv::drawMarker(img, canvas.ToPixel(g), kGoalColor, cv::MARKER_DIAMOND, 14, 3);
  }

  // Legend: title, then one swatch per robot.
  cv::putText(img, in.title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int x = 10;
  for (size_t i = 0; i < in.robots.size(); ++i) {
    cv::rectangle(img, {x, 34}, {x + 18, 50}, RobotColor(static_cast<int>(i)), cv::FILLED);
    cv::putText(img, in.robots[i].id, {x + 22, 48}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    x += 40 + 10 * static_cast<int>(in.robots[i].id.size());
  }
  const std::string key =
      "thick: true path, thin: estimate (localized), dots: echoes, X: collision, diamond: goal reached, cyan: glass, brown: tables";
  const int key_width = cv::getTextSize(key, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, nullptr).width;
  if (options.key) cv::putText(img, key, {std::max(x + 10, img.cols - key_width - 10), 48}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

}  // namespace sonarfleet::viz
