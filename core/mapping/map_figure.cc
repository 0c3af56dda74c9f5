#include "core/mapping/map_figure.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace sonarfleet::mapping {

namespace {

cv::Mat ProbabilityImage(const grid::OccupancyGrid& map) {
  cv::Mat img(map.height(), map.width(), CV_8UC3);
  for (int cy = 0; cy < map.height(); ++cy) {
    auto* row = img.ptr<cv::Vec3b>(map.height() - 1 - cy);  // image row 0 is the top of the map
    for (int cx = 0; cx < map.width(); ++cx) {
      const float l = map.LogOdds(cx, cy);
      if (l == 0.f) {
        row[cx] = {215, 200, 190};
        continue;
      }
      const auto v = static_cast<uint8_t>(std::lround(255.0 * (1.0 - map.Probability(cx, cy))));
      row[cx] = {v, v, v};
    }
  }
  return img;
}

bool Near(const grid::OccupancyGrid& g, int cx, int cy, int k) {
  for (int dy = -k; dy <= k; ++dy)
    for (int dx = -k; dx <= k; ++dx)
      if (g.IsOccupied(cx + dx, cy + dy)) return true;
  return false;
}

}  // namespace

cv::Mat RenderOccupiedErrors(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference,
                             const std::vector<uint8_t>* mask, int tolerance_cells) {
  assert(map.geometry() == reference.geometry());
  cv::Mat img(map.height(), map.width(), CV_8UC3);
  for (int cy = 0; cy < map.height(); ++cy) {
    auto* row = img.ptr<cv::Vec3b>(map.height() - 1 - cy);
    for (int cx = 0; cx < map.width(); ++cx) {
      const bool seen = !mask || (*mask)[map.geometry().Index(cx, cy)];
      cv::Vec3b c = map.IsFree(cx, cy) ? cv::Vec3b(255, 255, 255) : cv::Vec3b(225, 225, 225);
      if (map.IsOccupied(cx, cy))
        c = Near(reference, cx, cy, tolerance_cells) ? cv::Vec3b(40, 170, 40) : cv::Vec3b(40, 40, 220);
      else if (reference.IsOccupied(cx, cy) && seen && !Near(map, cx, cy, tolerance_cells))
        c = cv::Vec3b(220, 90, 20);
      row[cx] = c;
    }
  }
  return img;
}

cv::Mat RenderMapPanels(const std::vector<MapPanel>& panels, const MapFigureOptions& options) {
  std::vector<cv::Mat> images;
  int width = 0, height = 0;
  for (const MapPanel& p : panels) {
    if (!p.map || p.map->width() == 0 || p.map->height() == 0) {
      images.emplace_back(cv::Mat(1, 1, CV_8UC3, cv::Scalar(255, 255, 255)));
      continue;
    }
    const double scale = static_cast<double>(options.panel_width_px) / p.map->width();
    cv::Mat scaled;
    cv::resize(ProbabilityImage(*p.map), scaled, cv::Size(), scale, scale, cv::INTER_NEAREST);
    if (options.trajectory.size() >= 2) {
      const grid::GridGeometry& g = p.map->geometry();
      std::vector<cv::Point> line;
      for (const Eigen::Vector2d& q : options.trajectory) {
        const Eigen::Vector2d c = g.WorldToGrid(q);
        line.emplace_back(static_cast<int>(std::lround(c.x() * scale)),
                          static_cast<int>(std::lround((g.height - c.y()) * scale)));
      }
      cv::polylines(scaled, line, false, cv::Scalar(60, 140, 255), 1, cv::LINE_AA);
    }
    images.push_back(scaled);
  }
  for (const cv::Mat& m : images) {
    width += m.cols;
    height = std::max(height, m.rows);
  }
  width += options.gap_px * static_cast<int>(std::max<size_t>(1, images.size()) - 1);
  cv::Mat out(height + options.caption_height_px, std::max(1, width), CV_8UC3, cv::Scalar(255, 255, 255));
  int x = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    images[i].copyTo(out(cv::Rect(x, options.caption_height_px, images[i].cols, images[i].rows)));
    cv::putText(out, panels[i].caption, cv::Point(x + 6, options.caption_height_px - 10), cv::FONT_HERSHEY_SIMPLEX,
                0.7, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    x += images[i].cols + options.gap_px;
  }
  return out;
}

}  // namespace sonarfleet::mapping
