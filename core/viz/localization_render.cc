#include "core/viz/localization_render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/viz/run_render.h"

namespace sonarfleet::viz {

namespace {
cv::Point ToPixel(const grid::GridGeometry& g, double scale, int top, const Eigen::Vector2d& p) {
  const Eigen::Vector2d c = g.WorldToGrid(p);
  return {static_cast<int>(std::lround(c.x() * scale)), top + static_cast<int>(std::lround((g.height - c.y()) * scale))};
}
}  // namespace

cv::Mat RenderLocalization(const LocalizationRenderInput& in, int target_width_px) {
  // The run renderer draws the map and the legend; trajectories and clouds go on top.
  RenderInput base;
  base.map = in.map;
  base.title = in.title;
  RenderOptions ro;
  ro.target_width_px = target_width_px;
  ro.key = false;
  cv::Mat img = RenderRun(base, ro);
  const grid::GridGeometry& g = in.map->geometry();
  const double scale = std::max(1.0, std::round(static_cast<double>(target_width_px) / g.width));
  const int top = ro.legend_height_px;

  for (size_t k = 0; k < in.clouds.size(); ++k) {
    const cv::Scalar color = RobotColor(static_cast<int>(k) + 3);
    // At most ~4000 dots per cloud, evenly through it, so a global cloud stays readable.
    const auto& cloud = in.clouds[k].second;
    const size_t stride = std::max<size_t>(1, cloud.size() / 4000);
    for (size_t i = 0; i < cloud.size(); i += stride)
      cv::circle(img, ToPixel(g, scale, top, {cloud[i].x, cloud[i].y}), 1, color, cv::FILLED);
  }
  for (size_t i = 1; i < in.frames.size(); ++i) {
    const Eigen::Vector2d a = in.frames[i - 1].truth.translation(), b = in.frames[i].truth.translation();
    if ((b - a).norm() > 1.0) continue;  // a kidnapping: no line across the map
    cv::line(img, ToPixel(g, scale, top, a), ToPixel(g, scale, top, b), cv::Scalar(40, 160, 40), 2, cv::LINE_AA);
  }
  // Estimate: blue where localized, red segments where localized more than 1 m off.
  for (size_t i = 1; i < in.frames.size(); ++i) {
    const auto& a = in.frames[i - 1];
    const auto& b = in.frames[i];
    if (!a.localized || !b.localized) continue;
    const bool wrong = (b.estimate.translation() - b.truth.translation()).norm() > 1.0;
    cv::line(img, ToPixel(g, scale, top, a.estimate.translation()), ToPixel(g, scale, top, b.estimate.translation()),
             wrong ? cv::Scalar(0, 0, 230) : cv::Scalar(200, 90, 20), 2, cv::LINE_AA);
  }
  int x = 10;
  auto legend = [&](const std::string& text, const cv::Scalar& c) {
    cv::rectangle(img, {x, 34}, {x + 18, 50}, c, cv::FILLED);
    cv::putText(img, text, {x + 22, 48}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 30 + 8 * static_cast<int>(text.size());
  };
  legend("truth", cv::Scalar(40, 160, 40));
  legend("estimate (localized)", cv::Scalar(200, 90, 20));
  legend("localized > 1 m off", cv::Scalar(0, 0, 230));
  for (size_t k = 0; k < in.clouds.size(); ++k) legend("particles: " + in.clouds[k].first, RobotColor(static_cast<int>(k) + 3));
  return img;
}

}  // namespace sonarfleet::viz
