// ApplyOffsets (nominal model -> simulated truth) and the sonar ring's group count.
#include "core/robot/robot_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::robot {
namespace {

RobotModel Nominal() {
  RobotModel m;
  m.name = "test";
  m.kinematics.wheel_radius_left_m = 0.04;
  m.kinematics.wheel_radius_right_m = 0.04;
  m.kinematics.baseline_m = 0.30;
  for (int i = 0; i < 4; ++i) {
    SonarMount s;
    s.index = 10 + i;  // indices need not start at 0
    const double th = i * M_PI / 2;
    s.pose = geometry::Pose2(0.15 * std::cos(th), 0.15 * std::sin(th), geometry::NormalizeAngle(th));
    s.group = i % 2;
    m.sonar.mounts.push_back(s);
  }
  return m;
}

TEST(ApplyOffsetsTest, NoOffsetsIsTheNominalModel) {
  const RobotModel n = Nominal();
  const auto t = ApplyOffsets(n, TrueOffsets());
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->kinematics.wheel_radius_left_m, n.kinematics.wheel_radius_left_m);
  EXPECT_EQ(t->kinematics.baseline_m, n.kinematics.baseline_m);
  ASSERT_EQ(t->sonar.mounts.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(t->sonar.mounts[i].pose.ToVector(), n.sonar.mounts[i].pose.ToVector());
}

TEST(ApplyOffsetsTest, PercentagesScaleTheKinematics) {
  TrueOffsets o;
  o.wheel_radius_left_pct = 2.0;
  o.wheel_radius_right_pct = -1.5;
  o.baseline_pct = 3.0;
  const RobotModel n = Nominal();
  const auto t = ApplyOffsets(n, o);
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_NEAR(t->kinematics.wheel_radius_left_m, 0.04 * 1.02, 1e-15);
  EXPECT_NEAR(t->kinematics.wheel_radius_right_m, 0.04 * 0.985, 1e-15);
  EXPECT_NEAR(t->kinematics.baseline_m, 0.30 * 1.03, 1e-15);
  // Everything else is copied; the nominal model is untouched.
  EXPECT_EQ(t->name, "test");
  EXPECT_EQ(t->kinematics.ticks_per_revolution, n.kinematics.ticks_per_revolution);
  EXPECT_EQ(n.kinematics.wheel_radius_left_m, 0.04);
}

TEST(ApplyOffsetsTest, SonarDeltaIsComposedInTheMountFrame) {
  // true = nominal * delta: a delta of 1 cm along the sensor's own x axis moves the sonar
  // facing +y (index 11, at 90 deg) by 1 cm along the base frame's +y.
  TrueOffsets o;
  o.sonars.push_back({11, geometry::Pose2(0.01, 0.0, 0.05)});
  o.sonars.push_back({13, geometry::Pose2(0.0, 0.02, 0.0)});
  const RobotModel n = Nominal();
  const auto t = ApplyOffsets(n, o);
  ASSERT_TRUE(t.ok()) << t.error();
  const geometry::Pose2& s11 = t->sonar.mounts[1].pose;
  EXPECT_EQ(t->sonar.mounts[1].index, 11);
  EXPECT_NEAR(s11.x, 0.0, 1e-12);
  EXPECT_NEAR(s11.y, 0.16, 1e-12);
  EXPECT_NEAR(s11.theta, M_PI / 2 + 0.05, 1e-12);
  // Sonar 13 faces -y; its own +y is the base frame's +x.
  const geometry::Pose2& s13 = t->sonar.mounts[3].pose;
  EXPECT_NEAR(s13.x, 0.02, 1e-12);
  EXPECT_NEAR(s13.y, -0.15, 1e-12);
  // Sonars without an offset keep their pose.
  EXPECT_EQ(t->sonar.mounts[0].pose.ToVector(), n.sonar.mounts[0].pose.ToVector());
  EXPECT_EQ(t->sonar.mounts[2].pose.ToVector(), n.sonar.mounts[2].pose.ToVector());
}

TEST(ApplyOffsetsTest, UnknownSonarIndexIsAnError) {
  TrueOffsets o;
  o.sonars.push_back({11, geometry::Pose2(0.01, 0.0, 0.0)});
  o.sonars.push_back({4, geometry::Pose2(0.01, 0.0, 0.0)});
  const auto t = ApplyOffsets(Nominal(), o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().find("sonar 4"), std::string::npos) << t.error();
  EXPECT_NE(t.error().find("'test'"), std::string::npos) << t.error();
}

TEST(SonarRingTest, NumGroupsIsLargestGroupPlusOne) {
  SonarRing ring;
  EXPECT_EQ(ring.num_groups(), 0);
  ring.mounts.push_back({0, {}, 0});
  EXPECT_EQ(ring.num_groups(), 1);
  ring.mounts.push_back({1, {}, 3});
  EXPECT_EQ(ring.num_groups(), 4);
  EXPECT_EQ(Nominal().sonar.num_groups(), 2);
}

}  // namespace
}  // namespace sonarfleet::robot
