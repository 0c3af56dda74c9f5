// RenderRun: image size and layout, map colours, and each robot's trajectory drawn in
// its colour where its poses are.
#include "core/viz/run_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

namespace sonarfleet::viz {
namespace {

constexpr double kRes = 0.05;

// 100 x 50 free cells (5 m x 2.5 m) with an offset origin; one occupied and one unknown cell.
grid::OccupancyGrid Map() {
  grid::GridGeometry g;
  g.resolution_m = kRes;
  g.origin = geometry::Pose2(-1.0, 2.0, 0.0);
  g.width = 100;
  g.height = 50;
  grid::OccupancyGrid map(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) map.SetProbability(cx, cy, 0.01);
  map.SetProbability(10, 40, 0.99);
  map.SetLogOdds(80, 5, 0.f);
  return map;
}

cv::Vec3b Bgr(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<uint8_t>(s[0]), static_cast<uint8_t>(s[1]), static_cast<uint8_t>(s[2]));
}

// Largest per-channel difference.
int ColorDistance(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

// Pixel of a map-frame point: map scaled by `scale` below a legend `top` rows high, map
// +y up (image rows grow downwards). Pixel (col, row) covers [col, col+1) x [row, row+1).
cv::Point Pixel(const grid::OccupancyGrid& map, const Eigen::Vector2d& p, int scale, int top) {
  const Eigen::Vector2d g = map.geometry().WorldToGrid(p);
  return {static_cast<int>(std::floor(g.x() * scale)),
          top + static_cast<int>(std::floor((map.height() - g.y()) * scale))};
}

TEST(RunRenderTest, ImageSizeAndMapColours) {
  const grid::OccupancyGrid map = Map();
  RenderInput in;
  in.map = &map;
  in.title = "test run";
  RenderOptions opt;
  opt.target_width_px = 400;  // 4 px per cell
  opt.legend_height_px = 60;
  const cv::Mat img = RenderRun(in, opt);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.cols, 400);
  EXPECT_EQ(img.rows, 50 * 4 + 60);
  // Cell (10, 40) is occupied: image rows 60 + (50 - 1 - 40) * 4 .. + 3, columns 40..43.
  const int scale = 4, top = 60;
  for (int dy = 0; dy < scale; ++dy)
    for (int dx = 0; dx < scale; ++dx) {
      EXPECT_EQ(img.at<cv::Vec3b>(top + 9 * scale + dy, 10 * scale + dx), cv::Vec3b(40, 40, 40));
      EXPECT_EQ(img.at<cv::Vec3b>(top + 44 * scale + dy, 80 * scale + dx), cv::Vec3b(200, 200, 200));
    }
  // Its neighbours are free (white).
  EXPECT_EQ(img.at<cv::Vec3b>(top + 9 * scale + 1, 9 * scale + 1), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(top + 10 * scale + 1, 10 * scale + 1), cv::Vec3b(255, 255, 255));
  // The legend band above the map is white apart from the title text.
  EXPECT_EQ(img.at<cv::Vec3b>(top - 2, 399), cv::Vec3b(255, 255, 255));
}

TEST(RunRenderTest, ScaleFollowsTheTargetWidth) {
  const grid::OccupancyGrid map = Map();
  RenderInput in;
  in.map = &map;
  RenderOptions opt;
  opt.target_width_px = 1000;  // 10 px per cell
  opt.legend_height_px = 30;
  const cv::Mat img = RenderRun(in, opt);
  EXPECT_EQ(img.cols, 1000);
  EXPECT_EQ(img.rows, 500 + 30);
  // Narrower than the map: never below one pixel per cell.
  opt.target_width_px = 20;
  const cv::Mat small = RenderRun(in, opt);
  EXPECT_EQ(small.cols, 100);
  EXPECT_EQ(small.rows, 50 + 30);
}

TEST(RunRenderTest, TrajectoriesAreDrawnInTheRobotsColourWhereTheRobotWent) {
  const grid::OccupancyGrid map = Map();
  RenderInput in;
  in.map = &map;
  // Robot 0 drives along map y = 2.625 from x = -0.5 to 3.0, robot 1 up map x = 2.5.
  RenderRobot r0, r1;
  r0.id = "r0";
  r1.id = "r1";
  r0.radius_m = r1.radius_m = 0.1;
  for (int k = 0; k <= 35; ++k) r0.trajectory.emplace_back(-0.5 + 0.1 * k, 2.625, 0.0);
  for (int k = 0; k <= 15; ++k) r1.trajectory.emplace_back(2.5, 2.3 + 0.1 * k, M_PI / 2);
  in.robots = {r0, r1};
  RenderOptions opt;
  opt.target_width_px = 400;
  const int scale = 4, top = opt.legend_height_px;
  const cv::Mat img = RenderRun(in, opt);
  ASSERT_EQ(img.cols, 400);
  const cv::Vec3b c0 = Bgr(RobotColor(0)), c1 = Bgr(RobotColor(1));
  ASSERT_GT(ColorDistance(c0, c1), 50);
  // Along the middle of each line (away from the start and end circles and the crossing),
  // the pixel under the pose is the robot's colour. The 2 px anti-aliased line covers the
  // pixel under its centre with full coverage; allow a few levels of blending.
  constexpr int kAaTol = 8;
  for (double x : {0.2, 0.6, 1.0, 1.5, 2.0}) {
    const cv::Point p = Pixel(map, {x, 2.625}, scale, top);
    EXPECT_LE(ColorDistance(img.at<cv::Vec3b>(p), c0), kAaTol) << "x " << x << " at " << p;
    // 3 cells (12 px) to the side: the map's white.
    EXPECT_EQ(img.at<cv::Vec3b>(p + cv::Point(0, 12)), cv::Vec3b(255, 255, 255)) << "x " << x;
    EXPECT_EQ(img.at<cv::Vec3b>(p - cv::Point(0, 12)), cv::Vec3b(255, 255, 255)) << "x " << x;
  }
  for (double y : {2.9, 3.2, 3.4}) {
    const cv::Point p = Pixel(map, {2.5, y}, scale, top);
    EXPECT_LE(ColorDistance(img.at<cv::Vec3b>(p), c1), kAaTol) << "y " << y << " at " << p;
    EXPECT_EQ(img.at<cv::Vec3b>(p + cv::Point(12, 0)), cv::Vec3b(255, 255, 255)) << "y " << y;
  }
  // The end pose is a filled disc of the robot's radius (8 px): behind its nose line.
  const cv::Point end0 = Pixel(map, {3.0 - 0.05, 2.625 + 0.03}, scale, top);
  EXPECT_LE(ColorDistance(img.at<cv::Vec3b>(end0), c0), kAaTol) << end0;
  // Map y grows upwards in the image: robot 1's end (y = 3.8) is above its start.
  EXPECT_LT(Pixel(map, {2.5, 3.8}, scale, top).y, Pixel(map, {2.5, 2.3}, scale, top).y);
  // Where nobody went there is no robot colour.
  const cv::Point empty = Pixel(map, {0.5, 3.5}, scale, top);
  EXPECT_EQ(img.at<cv::Vec3b>(empty), cv::Vec3b(255, 255, 255));
}

// One robot "r0" on the test map with a collision or a goal at (1, 3); the image at 4 px per
// cell (400 px wide) and the pixel of (1, 3).
struct MarkerImage {
  cv::Mat img;
  cv::Point at;
};
MarkerImage RenderMarker(bool goal) {
  const grid::OccupancyGrid map = Map();
  RenderInput in;
  in.map = &map;
  RenderRobot r;
  r.id = "r0";
  (goal ? r.goals : r.collisions).push_back({1.0, 3.0});
  in.robots = {r};
  RenderOptions opt;
  opt.target_width_px = 400;
  return {RenderRun(in, opt), Pixel(map, {1.0, 3.0}, 4, opt.legend_height_px)};
}

TEST(RunRenderTest, CollisionsAreRedMarkers) {
  const MarkerImage m = RenderMarker(false);
  EXPECT_EQ(m.img.at<cv::Vec3b>(m.at), cv::Vec3b(0, 0, 255));
}

TEST(RunRenderTest, GoalsAreGreenDiamonds) {
  const MarkerImage m = RenderMarker(true);
  // The diamond's outline passes 7 px left and right of its centre, on the centre row.
  int green = 0;
  for (int dx = -8; dx <= 8; ++dx) green += m.img.at<cv::Vec3b>(m.at + cv::Point(dx, 0)) == cv::Vec3b(0, 150, 0);
  EXPECT_GE(green, 2);
  EXPECT_NE(m.img.at<cv::Vec3b>(m.at), cv::Vec3b(0, 0, 255));  // not a collision marker
}

TEST(RobotColorTest, TenDistinctColoursThenRepeat) {
  std::set<std::tuple<int, int, int>> seen;
  for (int i = 0; i < 10; ++i) {
    const cv::Scalar c = RobotColor(i);
    seen.insert({int(c[0]), int(c[1]), int(c[2])});
    EXPECT_NE(Bgr(c), cv::Vec3b(255, 255, 255)) << i;  // never invisible on free space
  }
  EXPECT_EQ(seen.size(), 10u);
  EXPECT_EQ(RobotColor(13), RobotColor(3));
}

}  // namespace
}  // namespace sonarfleet::viz
