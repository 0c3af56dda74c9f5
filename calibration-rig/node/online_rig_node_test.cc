#include "calibration-rig/node/online_rig_node.h"

#include <gtest/gtest.h>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/ground_truth_t.hpp>

#include <atomic>
#include <cmath>
#include <memory>

#include "calibration-rig/node/calibrate_command.h"
#include "calibration-rig/node/rig_model.h"
#include "calibration-rig/node/slam_reference.h"
#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/calibration/encoder_track.h"
#include "core/common/testing/scratch_dir.h"
#include "core/common/testing/test_grids.h"
#include "sim/engine/fleet_simulator.h"
#include "sim/engine/world.h"
#include "sim/node/fleet_sim_node.h"

namespace sonarfleet::rig {
namespace {

namespace ch = bridge::channels;

// fleet-sim (lockstep) and the online rig on one memq:// LCM in one thread: the simulator's
// wait for the rig's DRIVE dispatches the rig's handlers. The test stops the simulator once
// the rig is finished, and keeps the ground truth for scoring.
struct Harness {
  lcm::LCM lcm{"memq://"};
  std::unique_ptr<sim::FleetSimulator> sim;
  std::unique_ptr<sim::FleetSimNode> sim_node;
  std::unique_ptr<OnlineRigNode> rig;
  std::atomic<bool> stop{false};
  std::vector<geometry::StampedPose> truth;

  void OnDrive(const lcm::ReceiveBuffer*, const std::string&, const drive_command_t*) {
    if (rig->finished()) stop = true;
  }
  void OnTruth(const lcm::ReceiveBuffer*, const std::string&, const ground_truth_t* t) {
    if (auto m = bridge::FromLcm(*t)) truth.push_back({m->utime, m->pose});
  }
  void Run(sim::World world, lcm::LogFile* log, double max_sim_s, OnlineRigOptions ro = {},
           const grid::OccupancyGrid* floor_plan = nullptr) {
    ASSERT_TRUE(lcm.good());
    const sim::WorldRobot robot = world.robots.at(0);
    sim::FleetSimulatorOptions so;
    so.seed = 1;
    so.start_utime = 1'000'000;
    sim = std::make_unique<sim::FleetSimulator>(std::move(world), so);
    sim::FleetSimNodeOptions no;
    no.lockstep = true;
    no.speed = 0.0;
    no.duration_s = max_sim_s;
    no.quiet = true;
    sim_node = std::make_unique<sim::FleetSimNode>(lcm, *sim, no);
    ro.robot_id = robot.id;
    ro.start = robot.start;
    ro.slam = CalibrationSlamOptions();
    rig = std::make_unique<OnlineRigNode>(lcm, robot.nominal, ro, log, floor_plan);
    lcm.subscribe(ch::Drive(robot.id), &Harness::OnDrive, this);
    lcm.subscribe(ch::GroundTruth(robot.id), &Harness::OnTruth, this);
    sim_node->Run(stop);
  }
};

double RmsTo(const std::vector<geometry::StampedPose>& truth, const std::vector<geometry::StampedPose>& poses,
             double* max_m) {
  double ss = 0.0;
  int n = 0;
  *max_m = 0.0;
  for (const auto& p : poses) {
    const auto g = calibration::InterpolatePose(truth, p.utime, 100000);
    if (!g) continue;
    const double e = (g->translation() - p.pose.translation()).norm();
    ss += e * e;
    *max_m = std::max(*max_m, e);
    ++n;
  }
  return n > 0 ? std::sqrt(ss / n) : NAN;
}

TEST(OnlineRigNodeTest, DrivesTheCalibrationOnItsOwnSlamPoseAndRecordsIt) {
  auto world = sim::LoadWorld(sim::ResolveWorldPath("calibration-eval"), {sim::DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  // The room's free interior from the true map: the rows and columns that are mostly free
  // (the door recess in the bottom wall is a few free cells below the room).
  const grid::GridGeometry& g = world->map.geometry();
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int cy = 0; cy < g.height; ++cy) {
    int n = 0;
    for (int cx = 0; cx < g.width; ++cx) n += world->map.IsFree(cx, cy);
    if (n < g.width / 2) continue;
    lo.y() = std::min(lo.y(), g.CellCenter(0, cy).y() - 0.5 * g.resolution_m);
    hi.y() = std::max(hi.y(), g.CellCenter(0, cy).y() + 0.5 * g.resolution_m);
  }
  for (int cx = 0; cx < g.width; ++cx) {
    int n = 0;
    for (int cy = 0; cy < g.height; ++cy) n += world->map.IsFree(cx, cy);
    if (n < g.height / 2) continue;
    lo.x() = std::min(lo.x(), g.CellCenter(cx, 0).x() - 0.5 * g.resolution_m);
    hi.x() = std::max(hi.x(), g.CellCenter(cx, 0).x() + 0.5 * g.resolution_m);
  }
  testing_support::ScratchDir dir("online_rig_");
  const std::string log_path = dir.path() + "/drive.lcmlog";
  auto log = std::make_unique<lcm::LogFile>(log_path, "w");
  ASSERT_TRUE(log->good());
  Harness h;
  h.Run(std::move(*world), log.get(), 900.0);
  log.reset();
  ASSERT_EQ(h.rig->phase(), OnlineRigNode::Phase::kDone) << h.rig->error();
  EXPECT_DOUBLE_EQ(h.rig->progress(), 1.0);
  // The room it found from its own map (measured: 5-12 cm inside the true walls): the nearest
  // of 7 rays meets a wall smeared over two 5 cm cells by the scans' pose errors, and the SLAM
  // map is off the truth by its scale error (0.3-1.4 %, docs/calibration.md: up to 5 cm on
  // the 3.3 m ray to the far wall) and the pose's own error (a few cm). 0.15 m bounds that; it
  // is small against the manoeuvre's 0.8 m margin from the walls.
  EXPECT_NEAR(h.rig->room_axis_rad(), 0.0, 1.0 * M_PI / 180.0);
  EXPECT_NEAR(h.rig->room().min.x(), lo.x(), 0.15);
  EXPECT_NEAR(h.rig->room().min.y(), lo.y(), 0.15);
  EXPECT_NEAR(h.rig->room().max.x(), hi.x(), 0.15);
  EXPECT_NEAR(h.rig->room().max.y(), hi.y(), 0.15);
  // It steered on its SLAM pose: that pose stayed near the truth (grid matcher scale error
  // up to 1.4 % of the 6 m room: 8 cm), and the manoeuvre (5 min) was driven to the end.
  double max_m = 0.0;
  const double rms = RmsTo(h.truth, h.rig->online_trajectory(), &max_m);
  EXPECT_LT(rms, 0.08);
  EXPECT_LT(max_m, 0.15);
  EXPECT_GT(h.rig->sim_s(), 200.0);
  EXPECT_LT(h.rig->num_degenerate(), h.rig->num_scans() / 20);
  // The recording holds what the offline chain reads: every scan it matched, the odometry
  // at 50 Hz, the sonar at 20 Hz per group and the ground truth.
  auto recorded = ReadCalibrationLog(log_path, "ref");
  ASSERT_TRUE(recorded.ok()) << recorded.error();
  EXPECT_EQ(static_cast<int>(recorded->input.scans.size()), h.rig->num_scans());
  EXPECT_GT(recorded->input.encoders.size(), 4u * recorded->input.scans.size());
  EXPECT_GT(recorded->input.sonar.size(), 3u * recorded->input.scans.size());
  EXPECT_GT(recorded->ground_truth.size(), 4u * recorded->input.scans.size());
  EXPECT_EQ(recorded->rejected.Total(), 0);
}

// The reference robot (nominal = true model) at `start`.
sim::WorldRobot ReferenceRobot(const geometry::Pose2& start) {
  auto r = sim::ReferenceRobot(start);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? *r : sim::WorldRobot{};
}

// A walled area of w x h metres with the reference robot at `start`.
sim::World OpenWorld(double w_m, double h_m, const geometry::Pose2& start) {
  sim::World world;
  world.name = "open";
  world.map = testing_support::WalledRoom(static_cast<int>(w_m / 0.05), static_cast<int>(h_m / 0.05));
  world.robots = {ReferenceRobot(start)};
  return world;
}

TEST(OnlineRigNodeTest, RefusesWhenNoWallIsInTheLasersRange) {
  Harness h;
  h.Run(OpenWorld(30, 30, {15, 15, 0}), nullptr, 120.0);
  ASSERT_EQ(h.rig->phase(), OnlineRigNode::Phase::kFailed);
  EXPECT_NE(h.rig->error().find("no wall seen"), std::string::npos) << h.rig->error();
  EXPECT_LT(h.rig->sim_s(), 20.0);  // one look: a 1 s pause and a full turn
  EXPECT_GT(h.rig->sim_s(), 8.0);
}

TEST(OnlineRigNodeTest, RefusesARoomThatDoesNotCloseAfterItsMoves) {
  // A corridor 4 m wide and 40 m long: the side walls are seen, the ends never.
  Harness h;
  h.Run(OpenWorld(40, 4, {20, 2, 0}), nullptr, 300.0);
  ASSERT_EQ(h.rig->phase(), OnlineRigNode::Phase::kFailed);
  EXPECT_NE(h.rig->error().find("not closed"), std::string::npos) << h.rig->error();
  EXPECT_NE(h.rig->error().find("+x"), std::string::npos) << h.rig->error();
}

TEST(OnlineRigNodeTest, SurveysTheClassroomOnItsOwnSlamPose) {
  auto world = sim::LoadWorld(sim::ResolveWorldPath("classroom"), {sim::DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  const grid::OccupancyGrid floor_plan = sim::SonarGroundTruthMap(*world);
  world->robots = {ReferenceRobot(world->robots[0].start)};
  OnlineRigOptions ro;
  ro.mode = OnlineRigOptions::Mode::kSurvey;
  ro.route.goal_spacing_m = 3.0;  // a few goals: the test stays short
  Harness h;
  h.Run(std::move(*world), nullptr, 600.0, ro, &floor_plan);
  ASSERT_EQ(h.rig->phase(), OnlineRigNode::Phase::kDone) << h.rig->error();
  ASSERT_GT(h.rig->goals(), 3);
  EXPECT_GE(h.rig->goals_reached(), h.rig->goals() - 1);
  // Steered on its SLAM pose through the desks: that pose stayed within the navigator's
  // 0.4 m goal tolerance and much closer on average (measured ~3.5 cm on the full survey).
  double max_m = 0.0;
  EXPECT_LT(RmsTo(h.truth, h.rig->online_trajectory(), &max_m), 0.08);
  EXPECT_LT(max_m, 0.2);
}

TEST(OnlineRigNodeTest, ASurveyWithoutAFloorPlanIsRefused) {
  lcm::LCM lcm("memq://");
  auto model = LoadRigModel("reference");
  ASSERT_TRUE(model.ok()) << model.error();
  OnlineRigOptions ro;
  ro.mode = OnlineRigOptions::Mode::kSurvey;
  OnlineRigNode rig(lcm, *model, ro, nullptr, nullptr);
  EXPECT_EQ(rig.phase(), OnlineRigNode::Phase::kFailed);
  EXPECT_NE(rig.error().find("floor plan"), std::string::npos) << rig.error();
}

}  // namespace
}  // namespace sonarfleet::rig
