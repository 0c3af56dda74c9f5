#include "agents/node/reference_fit.h"

#include <gtest/gtest.h>

#include <memory>

#include "core/common/testing/test_grids.h"
#include "core/common/testing/test_robots.h"
#include "core/grid/distance_field.h"
#include "core/sensors/range_scene.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::agents {
namespace {

class ReferenceFitTest : public ::testing::Test {
 protected:
  ReferenceFitTest()
      : map_(testing_support::LRoom()),
        scene_(grid::DistanceField(map_, {true, 1e9}), {}),
        model_(testing_support::EightSonarRing()),
        table_(map_, model_.sonar.model) {
    // A drive along the L's long part, one scan per 0.2 m, the noise-free cone ranges.
    std::vector<geometry::StampedPose> poses;
    for (int k = 0; k < 25; ++k) {
      const int64_t utime = 1000000 + k * 100000;
      const geometry::Pose2 pose(1.2 + 0.2 * k, 1.6 + 0.1 * std::sin(k), 0.1 * k);
      poses.push_back({utime, pose});
      sensors::SonarScan scan;
      scan.utime = utime;
      for (const auto& m : model_.sonar.mounts) {
        const auto echo = sensors::ExpectedSonarEcho(scene_, pose * m.pose, model_.sonar.model);
        scan.readings.push_back({m.index, echo.range_m, echo.status, utime});
      }
      scans_.push_back(std::move(scan));
    }
    truth_ = mapping::Trajectory(poses);
    for (auto& p : poses) p.pose = p.pose * geometry::Pose2(0.4, 0.0, 0.15);
    shifted_ = mapping::Trajectory(poses);
  }

  grid::OccupancyGrid map_;
  sensors::RangeScene scene_;
  robot::RobotModel model_;
  localization::SonarRangeTable table_;
  std::vector<sensors::SonarScan> scans_;
  mapping::Trajectory truth_, shifted_;
};

TEST_F(ReferenceFitTest, ReadingsFitTheMapAtTheirOwnPosesAndNotElsewhere) {
  const ReferenceFit at_truth = FitAtPoses(table_, model_, {}, scans_, truth_);
  EXPECT_EQ(at_truth.readings, 25 * 8);
  EXPECT_EQ(at_truth.agree + at_truth.shorter + at_truth.longer + at_truth.silent, at_truth.readings);
  EXPECT_GE(at_truth.Share(at_truth.agree), 0.9);
  const ReferenceFit off = FitAtPoses(table_, model_, {}, scans_, shifted_);
  EXPECT_LT(off.Share(off.agree), at_truth.Share(at_truth.agree) - 0.2);
  EXPECT_LT(off.mean_log_likelihood, at_truth.mean_log_likelihood);
}

TEST_F(ReferenceFitTest, AMapThatCutsTheReadingsShortShowsAsLonger) {
  // A phantom wall along the drive, halfway to the real one south of it (y = 0.1 m): what
  // the sonars facing south read is longer than this map says.
  grid::OccupancyGrid phantom = map_;
  for (int cx = 2; cx < phantom.width() - 2; ++cx) phantom.SetProbability(cx, 16, 0.99);
  const localization::SonarRangeTable table(phantom, model_.sonar.model);
  const ReferenceFit fit = FitAtPoses(table, model_, {}, scans_, truth_);
  const ReferenceFit clean = FitAtPoses(table_, model_, {}, scans_, truth_);
  EXPECT_GT(fit.Share(fit.longer), clean.Share(clean.longer) + 0.1);
}

TEST_F(ReferenceFitTest, ReadingsWithoutAPoseOrAMountAreNotScored) {
  std::vector<sensors::SonarScan> scans = scans_;
  scans.front().utime = 1;  // before the trajectory
  scans.back().readings.push_back({42, 1.0, sensors::SonarStatus::kValid, scans.back().utime});  // no such sonar
  EXPECT_EQ(FitAtPoses(table_, model_, {}, scans, truth_).readings, 24 * 8);
}

}  // namespace
}  // namespace sonarfleet::agents
