#include "core/viz/run_plots.h"

#include <gtest/gtest.h>

#include "core/viz/run_render.h"

namespace sonarfleet::viz {
namespace {

constexpr int64_t kT0 = 5'000'000;  // 5 s: times are relative to the earliest message

geometry::Pose2 At(double x, double y) { return geometry::Pose2(x, y, 0.0); }

TEST(RunTimeline, ErrorIsEstimateMinusTheLatestFreshTruth) {
  RunTimelineBuilder b({});
  b.OnTruth("r0", kT0, At(0, 0));
  b.OnStatus("r0", kT0 + 50'000, {3, 4}, true, 3);   // 5 m from the truth 50 ms before
  b.OnTruth("r0", kT0 + 100'000, At(1, 0));
  b.OnStatus("r0", kT0 + 120'000, {1, 1}, false, 3);  // 1 m, not localized
  b.OnStatus("r0", kT0 + 300'000, {1, 0}, true, 9);   // truth 0.2 s old: not compared
  const RunTimeline t = b.Build();
  ASSERT_EQ(t.robots.size(), 1u);
  const RobotSeries& r = t.robots[0];
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_NEAR(r.errors[0].t_s, 0.05, 1e-12);
  EXPECT_NEAR(r.errors[0].error_m, 5.0, 1e-12);
  EXPECT_TRUE(r.errors[0].localized);
  EXPECT_NEAR(r.errors[1].error_m, 1.0, 1e-12);
  EXPECT_FALSE(r.errors[1].localized);
  EXPECT_NEAR(r.mean_error_localized_m, 5.0, 1e-12);  // only localized samples
  EXPECT_NEAR(r.max_error_localized_m, 5.0, 1e-12);
  EXPECT_NEAR(r.rmse_localized_m, 5.0, 1e-12);
  EXPECT_NEAR(r.wrong_place_fraction, 1.0, 1e-12) << "5 m off is the wrong place";
  EXPECT_NEAR(r.rmse_right_place_m, 0.0, 1e-12);
  EXPECT_NEAR(r.localized_fraction, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(t.duration_s, 0.3, 1e-12);
  // Navigation lane: following, then arrived (a goal).
  ASSERT_EQ(t.lanes.size(), 1u);
  ASSERT_EQ(t.lanes[0].changes.size(), 2u);
  EXPECT_EQ(t.lanes[0].changes[1].second, 9);
  ASSERT_EQ(t.lanes[0].goals_s.size(), 1u);
  EXPECT_NEAR(t.lanes[0].goals_s[0], 0.3, 1e-12);
  EXPECT_EQ(r.goals, 1);
}

TEST(RunTimeline, NoEchoRateIsCountedPerBinAndOverall) {
  RunTimelineBuilder b({});
  for (int i = 0; i < 40; ++i) b.OnSonar("r1", kT0 + i * 50'000, 4, i < 20 ? 1 : 0);  // 2 s: 25 % then 0 %
  b.OnCollision("r1", kT0 + 1'500'000);
  b.OnTask("t1", kT0, 1);
  b.OnTask("t1", kT0 + 500'000, 3);
  b.OnTask("t1", kT0 + 600'000, 3);  // no change: not a new span
  const RunTimeline t = b.Build();
  ASSERT_EQ(t.robots.size(), 1u);
  const RobotSeries& r = t.robots[0];
  ASSERT_EQ(r.sonar_readings.size(), 2u);  // 1.95 s in 1 s bins
  EXPECT_EQ(r.sonar_readings[0], 80);
  EXPECT_EQ(r.sonar_no_echo[0], 20);
  EXPECT_EQ(r.sonar_no_echo[1], 0);
  EXPECT_NEAR(r.no_echo_rate, 20.0 / 160.0, 1e-12);
  EXPECT_EQ(r.collisions, 1);
  ASSERT_EQ(t.lanes.size(), 2u);
  EXPECT_EQ(t.lanes[0].collisions_s.size(), 1u);
  EXPECT_TRUE(t.lanes[1].is_task);
  EXPECT_EQ(t.lanes[1].label, "task t1");
  EXPECT_EQ(t.lanes[1].changes.size(), 2u);
}

int CountColor(const cv::Mat& img, const cv::Rect& r, const cv::Scalar& c, int tol) {
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) + std::abs(p[1] - c[1]) + std::abs(p[2] - c[2]) <= tol) ++n;
    }
  return n;
}

// A log whose task messages carry wall-clock stamps and whose sensors carry sim time
// (a server that started before the simulator) spans 56 years: the bins stay bounded.
TEST(RunTimeline, MixedClocksDoNotBlowUpTheSonarBins) {
  RunTimelineBuilder b({});
  b.OnSonar("r0", kT0, 8, 2);
  b.OnTask("t1", 1'765'000'000'000'000, 2);  // 2025 on the wall clock
  const RunTimeline t = b.Build();
  ASSERT_EQ(t.robots.size(), 1u);
  EXPECT_LE(t.robots[0].sonar_readings.size(), 20000u);
  EXPECT_GT(t.sonar_bin_s, 1.0);
  EXPECT_EQ(t.robots[0].sonar_readings[0], 8);
  EXPECT_NEAR(t.robots[0].no_echo_rate, 0.25, 1e-12);
}

TEST(RunTimeline, WithTruthTheRunIsTheSimulatorsTimeAndWallStampsAreLeftOut) {
  RunTimelineBuilder b({});
  constexpr int64_t kWall = 1'797'198'120'000'000;  // an agent's status before it heard SIM_CLOCK
  b.OnStatus("r0", kWall, {0.0, 0.0}, false, 1);
  b.OnTask("t1", kWall + 5'000'000, 1);
  b.OnTruth("r0", kT0, geometry::Pose2(1.0, 1.0, 0.0));
  b.OnStatus("r0", kT0 + 500'000, {1.0, 1.1}, true, 3);
  b.OnTask("t1", kT0 + 1'000'000, 3);
  b.OnTruth("r0", kT0 + 60'000'000, geometry::Pose2(2.0, 1.0, 0.0));
  const RunTimeline t = b.Build();
  EXPECT_NEAR(t.duration_s, 60.0, 1e-9);
  EXPECT_EQ(t.off_clock_events, 2);
  ASSERT_EQ(t.lanes.size(), 2u);
  ASSERT_EQ(t.lanes[0].changes.size(), 1u);  // the robot's: following, at 0.5 s
  EXPECT_NEAR(t.lanes[0].changes[0].first, 0.5, 1e-9);
  ASSERT_EQ(t.lanes[1].changes.size(), 1u);  // the task's: active, at 1 s
  EXPECT_NEAR(t.lanes[1].changes[0].first, 1.0, 1e-9);
}

TEST(RunPlots, CurvesAndLanesAreWhereTheNumbersSay) {
  RunTimelineBuilder b({});
  for (int i = 0; i <= 100; ++i) {  // 10 s; r0 constantly 0.4 m off, localized; 10 % no echo
    const int64_t u = kT0 + i * 100'000;
    b.OnTruth("r0", u, At(0, 0));
    b.OnStatus("r0", u, {0.4, 0}, true, i < 50 ? 3 : 1);
    b.OnSonar("r0", u, 10, 1);
  }
  PlotLayout l;
  const cv::Mat img = RenderPlots(b.Build(), {}, &l);
  EXPECT_EQ(img.cols, 1200);
  EXPECT_EQ(l.error_max_m, 0.5);  // 0.4 m rounds up to a 0.5 m axis
  const cv::Scalar c = RobotColor(0);
  // The error curve is a horizontal line at 0.4 m; the no-echo curve one at 0.1.
  const int ye = l.Y(l.error_panel, 0.4, l.error_max_m);
  EXPECT_GT(CountColor(img, cv::Rect(l.X(2), ye - 2, l.X(8) - l.X(2), 5), c, 60), 200);
  EXPECT_EQ(CountColor(img, cv::Rect(l.X(2), l.Y(l.error_panel, 0.2, 0.5) - 2, l.X(8) - l.X(2), 5), c, 60), 0);
  const int yn = l.Y(l.no_echo_panel, 0.1, 1.0);
  EXPECT_GT(CountColor(img, cv::Rect(l.X(2), yn - 2, l.X(8) - l.X(2), 5), c, 60), 100);
  // The lane: "following" for the first 5 s, "idle" after.
  const cv::Rect lane_a(l.X(1), l.timeline_panel.y + 6, l.X(4) - l.X(1), 8);
  const cv::Rect lane_b(l.X(6), l.timeline_panel.y + 6, l.X(9) - l.X(6), 8);
  EXPECT_GT(CountColor(img, lane_a, StateColor(3, false), 10), lane_a.area() / 2);
  EXPECT_GT(CountColor(img, lane_b, StateColor(1, false), 10), lane_b.area() / 2);
  EXPECT_EQ(CountColor(img, lane_b, StateColor(3, false), 10), 0);
}

TEST(RunPlots, AnEmptyRunStillGivesAnImage) {
  PlotLayout l;
  const cv::Mat img = RenderPlots(RunTimelineBuilder({}).Build(), {}, &l);
  EXPECT_FALSE(img.empty());
  EXPECT_EQ(CountColor(img, l.error_panel, RobotColor(0), 60), 0);
}

}  // namespace
}  // namespace sonarfleet::viz
