#include "sim/engine/world.h"

#include <gtest/gtest.h>

#include <string>

#include "core/common/testing/scratch_dir.h"
#include "core/grid/distance_field.h"

namespace sonarfleet::sim {
namespace {

using testing_support::ScratchDir;

WorldLoadOptions Options() { return {DefaultRobotsDir()}; }

TEST(World, EveryShippedWorldLoadsWithRobotsInFreeSpace) {
  for (const std::string name : {"classroom", "office", "willow", "calibration"}) {
    SCOPED_TRACE(name);
    auto world = LoadWorld(ResolveWorldPath(name), Options());
    ASSERT_TRUE(world.ok()) << world.error();
    EXPECT_EQ(world->name, name);
    ASSERT_FALSE(world->robots.empty());
    grid::DistanceFieldOptions df;
    df.unknown_is_occupied = true;
    const grid::DistanceField field(world->map, df);
    for (const auto& r : world->robots) {
      // The simulator would report a collision at once for a start inside an obstacle.
      EXPECT_GT(field.At(r.start.translation()), r.truth.radius_m) << r.id;
      EXPECT_FALSE(r.nominal.sonar.mounts.empty());
    }
  }
}

TEST(World, ClassroomMatchesTheIssue) {
  auto world = LoadWorld(ResolveWorldPath("classroom"), Options());
  ASSERT_TRUE(world.ok()) << world.error();
  // About 12 x 8 m inside, with glass and desks.
  EXPECT_GE(world->map.geometry().width_m(), 12.0);
  EXPECT_GE(world->map.geometry().height_m(), 8.0);
  EXPECT_FALSE(world->glass.empty());
  EXPECT_FALSE(world->tables.empty());
  EXPECT_GE(world->robots.size(), 4u);
  // r0 has true parameters that differ from the nominal ones (calibration has work).
  EXPECT_NE(world->robots[0].truth.kinematics.baseline_m, world->robots[0].nominal.kinematics.baseline_m);
}

TEST(World, OfficeIsFortyMetres) {
  auto world = LoadWorld(ResolveWorldPath("office"), Options());
  ASSERT_TRUE(world.ok()) << world.error();
  EXPECT_NEAR(world->map.geometry().width_m(), 40.0, 2.5);
  EXPECT_NEAR(world->map.geometry().height_m(), 40.0, 2.5);
}

TEST(World, ReferenceRobotHasALaser) {
  auto world = LoadWorld(ResolveWorldPath("calibration"), Options());
  ASSERT_TRUE(world.ok()) << world.error();
  bool laser = false;
  for (const auto& r : world->robots) laser |= r.truth.laser.has_value();
  EXPECT_TRUE(laser);
}

TEST(World, TheReferenceRobotIsItsOwnTruth) {
  const auto ref = ReferenceRobot(geometry::Pose2{1.0, 2.0, 0.5});
  ASSERT_TRUE(ref.ok()) << ref.error();
  EXPECT_EQ(ref->id, "ref");
  EXPECT_TRUE(ref->truth.laser.has_value());
  EXPECT_EQ(ref->nominal.kinematics.baseline_m, ref->truth.kinematics.baseline_m);
  EXPECT_EQ(ref->start.y, 2.0);
  const auto missing = ReferenceRobot({}, "no-such-model");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("no-such-model"), std::string::npos) << missing.error();
}

const char* kMinimalMap =
    "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

void WriteRoomPgm(const ScratchDir& dir) {
  std::string pgm = "P5\n20 20\n255\n";
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) pgm += (x == 0 || y == 0 || x == 19 || y == 19) ? char(0) : char(254);
  dir.Write("room.pgm", pgm);
}

// fleet-sim --true-like calibration-eval:ref: the fleet robots get the rig robot's truth
// (wheels 5 % off, every sonar off its mount), so the rig's calibration is theirs too.
TEST(World, TheFleetCanHaveTheTrueParametersOfTheCalibratedRobot) {
  auto cal = LoadWorld(ResolveWorldPath("calibration-eval"), Options());
  ASSERT_TRUE(cal.ok()) << cal.error();
  const WorldRobot& ref = cal->robots.at(0);
  const robot::TrueOffsets o = TrueOffsetsOf(ref);
  EXPECT_NEAR(o.wheel_radius_left_pct, 5.0, 1e-9);  // as maps/calibration-eval.world.yaml says
  EXPECT_NEAR(o.wheel_radius_right_pct, -5.0, 1e-9);
  EXPECT_NEAR(o.baseline_pct, 5.0, 1e-9);
  ASSERT_EQ(o.sonars.size(), 8u);
  EXPECT_NEAR(o.sonars[0].delta.x, 0.020, 1e-9);
  EXPECT_NEAR(o.sonars[0].delta.theta, 3.0 * M_PI / 180, 1e-9);
  auto world = LoadWorld(ResolveWorldPath("classroom"), Options());
  ASSERT_TRUE(world.ok()) << world.error();
  const robot::RobotModel r0_truth = world->robots[0].truth;
  ASSERT_TRUE(GiveTrueParametersOf(ref, &*world).ok());
  for (const WorldRobot& r : world->robots) {
    SCOPED_TRACE(r.id);
    EXPECT_NEAR(r.truth.kinematics.wheel_radius_left_m, r.nominal.kinematics.wheel_radius_left_m * 1.05, 1e-12);
    EXPECT_NEAR(r.truth.kinematics.baseline_m, r.nominal.kinematics.baseline_m * 1.05, 1e-12);
    for (size_t i = 0; i < r.truth.sonar.mounts.size(); ++i) {
      // Same mounts as the rig robot's where the nominal mounts agree (both are the same platform).
      EXPECT_NEAR(r.truth.sonar.mounts[i].pose.x, ref.truth.sonar.mounts[i].pose.x, 1e-9);
      EXPECT_NEAR(r.truth.sonar.mounts[i].pose.theta, ref.truth.sonar.mounts[i].pose.theta, 1e-9);
    }
    EXPECT_EQ(r.truth.radius_m, r.nominal.radius_m);
  }
  EXPECT_NE(world->robots[0].truth.kinematics.wheel_radius_left_m, r0_truth.kinematics.wheel_radius_left_m)
      << "its own offsets (+2 %) are replaced";
}

TEST(World, ErrorsNameTheFileAndTheKey) {
  const ScratchDir dir("sonarfleet_world_test_");
  dir.Write("room.yaml", kMinimalMap);
  WriteRoomPgm(dir);
  const std::string good =
      "format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0]}\n";
  ASSERT_TRUE(LoadWorld(dir.Write("good.world.yaml", good), Options()).ok());

  struct Case {
    std::string text, expect;
  } cases[] = {
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0], spede: 1}\n",
       "robots[0]: unknown key 'spede'"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots: []\n", "robots"},
      {"format_version: 2\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0]}\n",
       "unsupported version"},
      {"format_version: 1\nname: t\nmap: none.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0]}\n",
       "none.yaml"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: nosuch, start: [1, 1, 0]}\n",
       "nosuch.yaml"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1]}\n",
       "robots[0].start"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0]}\n"
       "  - {id: a, model: default, start: [2, 1, 0]}\n",
       "duplicate robot id"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a, model: default, start: [1, 1, 0], "
       "true: {sonars: [{index: 42, dx_m: 0.1}]}}\n",
       "sonar 42"},
      {"format_version: 1\nname: t\nmap: room.yaml\nglass: [{from: [0, 0]}]\nrobots:\n  - {id: a, model: default, start: [1, 1, 0]}\n",
       "glass[0].to"},
      {"name: [unclosed\n", "YAML syntax error"},
      {"format_version: 1\nname: t\nmap: room.yaml\nrobots:\n  - {id: a_b, model: default, start: [1, 1, 0]}\n",
       "robots[0].id: robot id 'a_b'"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string path = dir.Write("bad" + std::to_string(k++) + ".world.yaml", c.text);
    auto world = LoadWorld(path, Options());
    ASSERT_FALSE(world.ok()) << c.text;
    EXPECT_NE(world.error().find(path), std::string::npos) << world.error();
    EXPECT_NE(world.error().find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << world.error();
  }
}

}  // namespace
}  // namespace sonarfleet::sim
