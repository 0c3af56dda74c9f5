// The side-by-side figure: size, captions area, grey levels by probability, unknown
// colour, row order (map row 0 at the bottom), and the error colours.
#include "core/mapping/map_figure.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::mapping {
namespace {

TEST(MapFigureTest, PanelsSideBySideWithGreyByProbability) {
  grid::OccupancyGrid a = testing_support::FreeGrid(100, 50);
  a.SetProbability(0, 0, 0.99);  // bottom-left cell occupied
  a.SetLogOdds(99, 49, 0.f);     // top-right unknown
  const grid::OccupancyGrid b = testing_support::FreeGrid(100, 50);
  MapFigureOptions o;
  o.panel_width_px = 200;  // 2 px per cell
  const cv::Mat img = RenderMapPanels({{&a, "a"}, {&b, "b"}}, o);
  ASSERT_EQ(img.cols, 2 * 200 + o.gap_px);
  ASSERT_EQ(img.rows, 100 + o.caption_height_px);
  const int top = o.caption_height_px;
  const cv::Vec3b occupied = img.at<cv::Vec3b>(top + 99, 0);  // bottom row of the image
  EXPECT_LT(occupied[0], 5);
  const cv::Vec3b free = img.at<cv::Vec3b>(top + 50, 50);
  EXPECT_GT(free[0], 250);  // p = 0.01: 252
  EXPECT_EQ(img.at<cv::Vec3b>(top, 199), cv::Vec3b(215, 200, 190));  // unknown, top right
  EXPECT_GT(img.at<cv::Vec3b>(top + 99, 200 + o.gap_px)[0], 250);   // panel b's bottom-left is free
}

TEST(MapFigureTest, ErrorColours) {
  grid::OccupancyGrid truth = testing_support::FreeGrid(10, 10);
  truth.SetProbability(2, 2, 0.99);
  truth.SetProbability(7, 7, 0.99);
  grid::OccupancyGrid map = testing_support::FreeGrid(10, 10);
  map.SetProbability(3, 2, 0.99);  // found within a cell
  map.SetProbability(5, 0, 0.99);  // phantom
  const cv::Mat img = RenderOccupiedErrors(map, truth, nullptr);
  EXPECT_EQ(img.at<cv::Vec3b>(9 - 2, 3), cv::Vec3b(40, 170, 40));  // green
  EXPECT_EQ(img.at<cv::Vec3b>(9 - 0, 5), cv::Vec3b(40, 40, 220));  // red
  EXPECT_EQ(img.at<cv::Vec3b>(9 - 7, 7), cv::Vec3b(220, 90, 20));  // blue: missed
  EXPECT_EQ(img.at<cv::Vec3b>(9 - 2, 2), cv::Vec3b(255, 255, 255));  // truth cell next to a found one
}

}  // namespace
}  // namespace sonarfleet::mapping
