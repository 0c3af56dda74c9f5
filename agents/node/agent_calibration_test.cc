// fleet-agent and its robot's calibration (issue 5 item 1, issue 3 item 6): what is
// accepted, what is refused and counted, and what applying it changes (MCL mounts with the
// particles kept, dead reckoning from the ticks, the twist sent to the nominal driver).
#include "agents/node/agent_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/calibration_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>

#include "agents/node/fleet_agent_node.h"
#include "core/bridge/auth.h"
#include "core/bridge/calibration_conversions.h"
#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/testing/scratch_dir.h"
#include "core/common/testing/test_grids.h"
#include "core/io/robot_model_io.h"

namespace sonarfleet::agents {
namespace {

namespace ch = bridge::channels;
constexpr double kDeg = M_PI / 180.0;

robot::RobotModel DefaultModel() {
  auto model = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/default.yaml");
  EXPECT_TRUE(model.ok()) << model.error();
  return *model;
}

// What the rig finds on a robot whose wheels are 5 % off and whose sonars 0 and 3 sit off
// their nominal mounts (the demo's rig-sim robot, maps/calibration-eval.world.yaml).
io::RobotCalibrationRecord Calibration(const robot::RobotModel& nominal, const std::string& robot_id) {
  io::RobotCalibrationRecord c;
  c.robot_id = robot_id;
  c.model = nominal.name;
  c.calibrated_utime = 1'700'000'000'000'000;
  c.description = "test";
  io::KinematicsCalibrationRecord k;
  k.wheel_radius_left_m = nominal.kinematics.wheel_radius_left_m * 1.05;
  k.wheel_radius_right_m = nominal.kinematics.wheel_radius_right_m * 0.95;
  k.baseline_m = nominal.kinematics.baseline_m * 1.05;
  c.kinematics = k;
  for (int index : {0, 3}) {
    io::SonarCalibrationRecord s;
    s.index = index;
    s.pose = nominal.sonar.mounts[index].pose * geometry::Pose2(0.02, -0.015, (index == 0 ? 4.0 : -5.0) * kDeg);
    c.sonars.push_back(s);
  }
  return c;
}

TEST(CheckCalibration, AcceptsTheRobotsOwnAndBuildsTheModelFromTheNominal) {
  const robot::RobotModel nominal = DefaultModel();
  const auto c = Calibration(nominal, "r0");
  const CalibrationCheck check = CheckCalibration(nominal, "r0", c);
  ASSERT_TRUE(check.ok) << check.detail;
  EXPECT_DOUBLE_EQ(check.model.kinematics.wheel_radius_left_m, c.kinematics->wheel_radius_left_m);
  EXPECT_DOUBLE_EQ(check.model.kinematics.baseline_m, c.kinematics->baseline_m);
  EXPECT_EQ(check.model.kinematics.ticks_per_revolution, nominal.kinematics.ticks_per_revolution);
  EXPECT_DOUBLE_EQ(check.model.sonar.mounts[3].pose.theta, c.sonars[1].pose.theta);
  EXPECT_DOUBLE_EQ(check.model.sonar.mounts[1].pose.theta, nominal.sonar.mounts[1].pose.theta) << "not calibrated";
  // Applying it to the calibrated model again gives the same model (built from the nominal).
  EXPECT_TRUE(SameCalibratedParameters(check.model, CheckCalibration(nominal, "r0", c).model));
  EXPECT_FALSE(SameCalibratedParameters(check.model, nominal));
}

TEST(CheckCalibration, RefusesAnotherRobotModelNonFiniteAndOutOfRangeValuesNamingTheField) {
  const robot::RobotModel nominal = DefaultModel();
  auto expect_refused = [&](io::RobotCalibrationRecord c, const std::string& reason, const std::string& field) {
    const CalibrationCheck check = CheckCalibration(nominal, "r0", c);
    EXPECT_FALSE(check.ok);
    EXPECT_EQ(check.reason, reason) << check.detail;
    EXPECT_NE(check.detail.find(field), std::string::npos) << check.detail;
  };
  expect_refused(Calibration(nominal, "r1"), "wrong_robot", "'r1'");
  auto c = Calibration(nominal, "r0");
  c.model = "reference";
  expect_refused(c, "wrong_model", "reference");
  c = Calibration(nominal, "r0");
  c.kinematics->wheel_radius_right_m = std::nan("");
  expect_refused(c, "not_finite", "wheel_radius_right_m");
  c = Calibration(nominal, "r0");
  c.kinematics->baseline_m = nominal.kinematics.baseline_m * 1.25;  // limit 20 %
  expect_refused(c, "out_of_range", "baseline_m");
  c = Calibration(nominal, "r0");
  c.kinematics->wheel_radius_left_m = 0.035 * 1000;  // mm for m
  expect_refused(c, "out_of_range", "wheel_radius_left_m");
  c = Calibration(nominal, "r0");
  c.sonars[0].pose.theta += 40 * kDeg;
  expect_refused(c, "out_of_range", "index 0");
  c = Calibration(nominal, "r0");
  c.sonars[1].pose.x = std::numeric_limits<double>::infinity();
  expect_refused(c, "not_finite", "index 3");
  c = Calibration(nominal, "r0");
  c.sonars[1].index = 12;
  expect_refused(c, "unknown_sonar", "index 12");
}

TEST(TwistForNominalDriver, TheNominalDriversWheelsTurnAsTheCalibratedModelNeeds) {
  const robot::RobotModel nominal = DefaultModel();
  const CalibrationCheck check = CheckCalibration(nominal, "r0", Calibration(nominal, "r0"));
  ASSERT_TRUE(check.ok);
  for (const kinematics::Twist t : {kinematics::Twist{0.4, 0.0}, kinematics::Twist{0.0, 1.0}, kinematics::Twist{0.3, -0.5}}) {
    const kinematics::Twist sent = TwistForNominalDriver(nominal.kinematics, check.model.kinematics, t);
    const auto driver = kinematics::ToWheelSpeeds(nominal.kinematics, sent);
    const auto needed = kinematics::ToWheelSpeeds(check.model.kinematics, t);
    EXPECT_NEAR(driver.left_radps, needed.left_radps, 1e-9);
    EXPECT_NEAR(driver.right_radps, needed.right_radps, 1e-9);
    // What the robot really does with those wheels (its true = calibrated kinematics).
    const auto real = kinematics::ToTwist(check.model.kinematics, driver);
    EXPECT_NEAR(real.v_mps, t.v_mps, 1e-9);
    EXPECT_NEAR(real.omega_radps, t.omega_radps, 1e-9);
    // And the driver's report of `sent` says what the robot really does.
    const auto back = TwistFromNominalDriver(nominal.kinematics, check.model.kinematics, sent);
    EXPECT_NEAR(back.v_mps, t.v_mps, 1e-9);
    EXPECT_NEAR(back.omega_radps, t.omega_radps, 1e-9);
  }
  // Uncorrected, the 5 % wheels would turn a straight line into an arc.
  const auto wrong = kinematics::ToTwist(check.model.kinematics, kinematics::ToWheelSpeeds(nominal.kinematics, {0.4, 0}));
  EXPECT_GT(std::abs(wrong.omega_radps), 0.1);
}

double Diff(const localization::Particle& a, const localization::Particle& b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.theta - b.theta),
                   std::abs(a.log_weight - b.log_weight)});
}

// SetMounts is the same filter as one built with the calibrated model, and keeps particles.
TEST(SonarMclSetMounts, EquivalentToAFilterBuiltWithTheCalibratedMounts) {
  const robot::RobotModel nominal = DefaultModel();
  const CalibrationCheck check = CheckCalibration(nominal, "r0", Calibration(nominal, "r0"));
  ASSERT_TRUE(check.ok);
  auto table = std::make_shared<localization::SonarRangeTable>(testing_support::LRoom(), nominal.sonar.model);
  localization::MclOptions o;
  localization::SonarMcl renewed(table, nominal, o, 7), built(table, check.model, o, 7), kept(table, nominal, o, 7);
  for (auto* f : {&renewed, &built, &kept}) f->InitializeUniform(3000);
  const auto before = renewed.particles();
  EXPECT_EQ(renewed.SetMounts(check.model.sonar.mounts), 8);
  ASSERT_EQ(renewed.particles().size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(renewed.particles()[i].x, before[i].x);
  std::vector<localization::SonarObservation> obs;
  for (int i = 0; i < 8; ++i) obs.push_back({i, 0.5 + 0.3 * i, true});
  for (auto* f : {&renewed, &built, &kept}) f->Correct(obs);
  // Weighed (and resampled) the same as the filter built with the calibrated mounts, and
  // differently from the one that kept the nominal mounts.
  ASSERT_EQ(renewed.particles().size(), built.particles().size());
  double max_diff_built = 0, max_diff_nominal = 0;
  for (size_t i = 0; i < renewed.particles().size(); ++i) {
    max_diff_built = std::max(max_diff_built, Diff(renewed.particles()[i], built.particles()[i]));
    if (i < kept.particles().size()) max_diff_nominal = std::max(max_diff_nominal, Diff(renewed.particles()[i], kept.particles()[i]));
  }
  EXPECT_EQ(max_diff_built, 0.0);
  EXPECT_GT(max_diff_nominal, 0.0) << "the mounts must change the weights";
}

struct Heard {
  std::vector<robot_status_t> status;
  void OnStatus(const lcm::ReceiveBuffer*, const std::string&, const robot_status_t* s) { status.push_back(*s); }
};

class AgentCalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = DefaultModel();
    map_ = testing_support::LRoom();
    table_ = std::make_shared<localization::SonarRangeTable>(map_, model_.sonar.model);
    options_.robot_id = "r0";
    options_.localizer.mcl.initial_particles = 2000;
    ASSERT_TRUE(options_.fleet_keys.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
    ASSERT_TRUE(options_.fleet_keys.Add({3, security::KeyRole::kRig, security::RandomSecret()}));
    lcm_.subscribe(ch::Status("r0"), &Heard::OnStatus, &heard_);
  }
  void Drain() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  // As the fleet server serves it: signed by the server key, on CALIBRATION_r0.
  void Serve(const io::RobotCalibrationRecord& c, int32_t key_id = 1) {
    calibration_t m = bridge::ToLcm(c, utime_);
    if (key_id != 0) bridge::Sign(&m, *options_.fleet_keys.Find(key_id), ++seq_, utime_);
    lcm_.publish(ch::Calibration("r0"), &m);
    Drain();
  }
  // Encoder ticks of both wheels turned by `revolutions` since the start.
  void Odometry(double left_rev, double right_rev) {
    sensors::OdometryMeasurement m;
    m.utime = utime_;
    m.ticks_per_revolution = model_.kinematics.ticks_per_revolution;
    m.left_ticks = std::llround(left_rev * m.ticks_per_revolution);
    m.right_ticks = std::llround(right_rev * m.ticks_per_revolution);
    const odometry_t msg = bridge::ToLcm(m, "r0");
    lcm_.publish(ch::Odometry("r0"), &msg);
    Drain();
  }
  const robot_status_t& Tick(FleetAgentNode& node) {
    utime_ += 200'000;
    node.Tick(utime_);
    Drain();
    EXPECT_FALSE(heard_.status.empty());
    return heard_.status.back();
  }
  int64_t Counter(const robot_status_t& s, const std::string& name) {
    for (const auto& c : s.counters)
      if (c.name == name) return c.value;
    return 0;
  }
  lcm::LCM lcm_{"memq://"};
  Heard heard_;
  robot::RobotModel model_;
  grid::OccupancyGrid map_;
  std::shared_ptr<localization::SonarRangeTable> table_;
  FleetAgentOptions options_;
  int64_t utime_ = 10'000'000;
  int64_t seq_ = 100;
};

TEST_F(AgentCalibrationTest, TheServedCalibrationIsAppliedOnceKeepingTheParticles) {
  FleetAgentNode node(lcm_, model_, map_, table_, options_);
  EXPECT_EQ(Tick(node).calibration_utime, 0) << "nominal parameters";
  const auto c = Calibration(model_, "r0");
  const auto particles = node.localizer().mcl().particles();
  Serve(c);
  EXPECT_EQ(node.calibrations_applied(), 1);
  EXPECT_EQ(node.calibration_utime(), c.calibrated_utime);
  EXPECT_DOUBLE_EQ(node.model().kinematics.wheel_radius_left_m, c.kinematics->wheel_radius_left_m);
  EXPECT_DOUBLE_EQ(node.model().sonar.mounts[0].pose.x, c.sonars[0].pose.x);
  ASSERT_EQ(node.localizer().mcl().particles().size(), particles.size());
  for (size_t i = 0; i < particles.size(); ++i) {
    ASSERT_EQ(node.localizer().mcl().particles()[i].x, particles[i].x);
    ASSERT_EQ(node.localizer().mcl().particles()[i].theta, particles[i].theta);
  }
  const robot_status_t& s = Tick(node);
  EXPECT_EQ(s.calibration_utime, c.calibrated_utime);
  // The server repeats it every second: nothing changes.
  const robot::RobotModel applied = node.model();
  for (int k = 0; k < 3; ++k) {
    Serve(c);
    Tick(node);
  }
  EXPECT_EQ(node.calibrations_applied(), 1);
  EXPECT_TRUE(SameCalibratedParameters(node.model(), applied));
  EXPECT_EQ(node.rejected().Total(), 0) << node.rejected().ToString();
  // A new calibration run is applied (from the nominal model, not on top of the last one).
  auto c2 = c;
  c2.calibrated_utime += 1;
  c2.kinematics->baseline_m = model_.kinematics.baseline_m * 0.98;
  Serve(c2);
  EXPECT_EQ(node.calibrations_applied(), 2);
  EXPECT_DOUBLE_EQ(node.model().kinematics.baseline_m, model_.kinematics.baseline_m * 0.98);
  EXPECT_DOUBLE_EQ(node.model().kinematics.wheel_radius_left_m, c.kinematics->wheel_radius_left_m);
}

TEST_F(AgentCalibrationTest, RefusedCalibrationsAreCountedInStatusAndTheModelStays) {
  FleetAgentNode node(lcm_, model_, map_, table_, options_);
  Tick(node);
  auto other = Calibration(model_, "r9");  // on CALIBRATION_r0
  Serve(other);
  auto nan = Calibration(model_, "r0");
  nan.kinematics->wheel_radius_left_m = std::nan("");
  Serve(nan);  // the message conversion refuses NaN
  auto far = Calibration(model_, "r0");
  far.sonars[0].pose.x += 0.3;
  Serve(far);
  Serve(Calibration(model_, "r0"), 0);  // unsigned
  Serve(Calibration(model_, "r0"), 3);  // signed by the rig, not the server
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};
  lcm_.publish(ch::Calibration("r0"), garbage, sizeof(garbage));
  Drain();
  // A file of another format version, and one that is not there.
  testing_support::ScratchDir dir("agentcal");
  ASSERT_TRUE(io::SaveCalibration(dir.Path("cal.yaml"), Calibration(model_, "r0")).ok());
  std::ifstream in(dir.Path("cal.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("format_version: 1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 17, "format_version: 2");
  std::ofstream(dir.Path("v2.yaml")) << text;
  EXPECT_FALSE(node.ApplyCalibrationFile(dir.Path("v2.yaml")));
  EXPECT_FALSE(node.ApplyCalibrationFile(dir.Path("missing.yaml")));

  EXPECT_EQ(node.calibrations_applied(), 0);
  EXPECT_EQ(node.calibration_utime(), 0);
  EXPECT_TRUE(SameCalibratedParameters(node.model(), model_));
  EXPECT_EQ(node.rejected().Get("calibration_wrong_robot"), 1);
  EXPECT_EQ(node.rejected().Get("calibration_malformed"), 2);  // NaN + garbage
  EXPECT_EQ(node.rejected().Get("calibration_out_of_range"), 1);
  EXPECT_EQ(node.rejected().Get("calibration_bad_signature"), 1) << node.rejected().ToString();  // unsigned
  EXPECT_EQ(node.rejected().Get("calibration_wrong_key_role"), 1) << node.rejected().ToString();
  EXPECT_EQ(node.rejected().Get("calibration_unreadable"), 2);
  const robot_status_t& s = Tick(node);
  EXPECT_EQ(s.calibration_utime, 0);
  EXPECT_EQ(Counter(s, "calibration_unreadable"), 2);
  EXPECT_EQ(Counter(s, "calibration_wrong_robot"), 1);
  // The file of the right version is taken.
  EXPECT_TRUE(node.ApplyCalibrationFile(dir.Path("cal.yaml")));
  EXPECT_EQ(node.calibrations_applied(), 1);
  EXPECT_TRUE(node.ApplyCalibrationFile(dir.Path("cal.yaml")));
  EXPECT_EQ(node.calibrations_applied(), 1) << "the same file again is a no-op";
}

// The dead reckoning comes from the ticks with the calibrated wheels from the moment the
// calibration is applied (STATUS distance_travelled_m integrates the agent's odometry).
TEST_F(AgentCalibrationTest, OdometryIsReintegratedFromTheTicksWithTheCalibratedWheels) {
  FleetAgentNode node(lcm_, model_, map_, table_, options_);
  const auto& k = model_.kinematics;
  const double rev = 2 * M_PI;
  Odometry(0, 0);
  Odometry(3, 3);  // 3 revolutions of both wheels: straight on
  const double nominal_m = 3 * rev * (k.wheel_radius_left_m + k.wheel_radius_right_m) / 2;
  EXPECT_NEAR(Tick(node).distance_travelled_m, nominal_m, 1e-6);
  auto c = Calibration(model_, "r0");
  c.kinematics->wheel_radius_right_m = c.kinematics->wheel_radius_left_m;  // straight with equal wheels
  ASSERT_TRUE(node.ApplyCalibration(c, "test"));
  Odometry(5, 5);  // 2 more revolutions, now of the calibrated wheels
  const double calibrated_m = 2 * rev * c.kinematics->wheel_radius_left_m;
  EXPECT_NEAR(Tick(node).distance_travelled_m, nominal_m + calibrated_m, 1e-6);
  // (The sum is exact only if the frame did not jump at the switch.) The radii differ by
  // far more than the tolerance, so the nominal wheels would fail this.
  EXPECT_GT(calibrated_m - 2 * rev * k.wheel_radius_left_m, 1e-3);
}

TEST_F(AgentCalibrationTest, TheDirectiveNamesTheMapVersion) {
  FleetAgentNode node(lcm_, model_, map_, table_, options_);
  EXPECT_EQ(node.directed_map_version(), 0);
  Tick(node);
  robot_directive_t d{};
  d.utime = utime_;
  d.robot_id = "r0";
  d.mode = robot_directive_t::MODE_IDLE;
  d.map_version = 4;
  bridge::Sign(&d, *options_.fleet_keys.Find(1), ++seq_, utime_);
  lcm_.publish(ch::Directive("r0"), &d);
  Drain();
  EXPECT_EQ(node.directed_map_version(), 4);
  d.map_version = 9;
  bridge::Sign(&d, *options_.fleet_keys.Find(3), ++seq_, utime_);  // not the server's key
  lcm_.publish(ch::Directive("r0"), &d);
  Drain();
  EXPECT_EQ(node.directed_map_version(), 4) << "only a valid directive names the version";
}

// --require-calibration: on nominal parameters the robot takes no task and says why
// (ERROR_NO_CALIBRATION); once its calibration is applied it takes the next one.
TEST_F(AgentCalibrationTest, WithCalibrationRequiredNoTaskIsTakenUntilOneIsApplied) {
  options_.require_calibration = true;
  FleetAgentNode node(lcm_, model_, map_, table_, options_);
  Tick(node);
  auto run = [&](const std::string& task) {
    robot_directive_t d{};
    d.utime = utime_;
    d.robot_id = "r0";
    d.mode = robot_directive_t::MODE_RUN;
    d.has_task = true;
    d.task.task_id = task;
    d.task.target.x_m = 4.0;
    d.task.target.y_m = 3.0;
    d.task.tolerance_xy_m = 0.2;
    d.task.tolerance_theta_rad = -1;
    bridge::Sign(&d, *options_.fleet_keys.Find(1), ++seq_, utime_);
    lcm_.publish(ch::Directive("r0"), &d);
    Drain();
  };
  run("t1");
  const robot_status_t& before = Tick(node);
  EXPECT_EQ(before.error_code, robot_status_t::ERROR_NO_CALIBRATION) << before.error_detail;
  EXPECT_EQ(before.task_id, "");
  EXPECT_EQ(Counter(before, "task_without_calibration"), 1);
  Serve(Calibration(model_, "r0"));
  run("t1");
  const robot_status_t& after = Tick(node);
  EXPECT_EQ(after.task_id, "t1");
  EXPECT_NE(after.error_code, robot_status_t::ERROR_NO_CALIBRATION);
  // Without the requirement a robot on nominal parameters takes tasks as before.
  options_.require_calibration = false;
  FleetAgentNode free_node(lcm_, model_, map_, table_, options_);
  Tick(free_node);
  run("t2");
  ASSERT_TRUE(free_node.navigator().goal().has_value());
  EXPECT_EQ(free_node.navigator().goal()->id, "t2");
}

}  // namespace
}  // namespace sonarfleet::agents
