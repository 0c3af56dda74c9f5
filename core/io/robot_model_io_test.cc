// Loading config/robots/*.yaml: the shipped models' values, and every kind of bad file
// giving an error that names the file and the key.
#include "core/io/robot_model_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string ConfigPath(const std::string& name) {
  return std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/" + name;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the only occurrence of `from`; fails the test if there is not exactly one.
std::string ReplaceOnce(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "'" << from << "' does not occur exactly once";
    return text;
  }
  return text.substr(0, at) + to + text.substr(at + from.size());
}

using testing_support::ScratchDir;

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

TEST(LoadRobotModelTest, DefaultModel) {
  const auto r = LoadRobotModel(ConfigPath("default.yaml"));
  ASSERT_TRUE(r.ok()) << r.error();
  const robot::RobotModel& m = *r;
  EXPECT_EQ(m.name, "default");
  EXPECT_DOUBLE_EQ(m.radius_m, 0.17);
  EXPECT_DOUBLE_EQ(m.slip_std_fraction, 0.02);
  EXPECT_DOUBLE_EQ(m.kinematics.wheel_radius_left_m, 0.04);
  EXPECT_DOUBLE_EQ(m.kinematics.wheel_radius_right_m, 0.04);
  EXPECT_DOUBLE_EQ(m.kinematics.baseline_m, 0.30);
  EXPECT_EQ(m.kinematics.ticks_per_revolution, 1200);
  EXPECT_DOUBLE_EQ(m.limits.max_v_mps, 0.5);
  EXPECT_DOUBLE_EQ(m.limits.max_omega_radps, 2.0);
  EXPECT_DOUBLE_EQ(m.limits.max_accel_mps2, 1.0);
  EXPECT_DOUBLE_EQ(m.limits.max_alpha_radps2, 4.0);
  const sensors::SonarModelOptions& o = m.sonar.model;
  EXPECT_NEAR(o.half_angle_rad, 15 * kDeg, 1e-12);
  EXPECT_NEAR(o.critical_angle_rad, 30 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(o.min_range_m, 0.02);
  EXPECT_DOUBLE_EQ(o.max_range_m, 4.0);
  EXPECT_DOUBLE_EQ(o.range_noise_std_m, 0.003);
  EXPECT_DOUBLE_EQ(o.range_noise_std_per_m, 0.004);
  EXPECT_DOUBLE_EQ(o.dropout_probability, 0.002);
  EXPECT_DOUBLE_EQ(o.dropout_probability_per_m, 0.007);
  EXPECT_DOUBLE_EQ(o.outlier_short_probability, 0.008);
  EXPECT_DOUBLE_EQ(o.outlier_long_probability, 0.008);
  EXPECT_DOUBLE_EQ(o.late_echo_probability, 0.25);
  EXPECT_DOUBLE_EQ(o.late_echo_max_extra_fraction, 0.8);  // not in the file: the default
  EXPECT_EQ(o.rays_per_cone, 11);
  EXPECT_DOUBLE_EQ(m.sonar.group_period_s, 0.025);
  EXPECT_DOUBLE_EQ(m.sonar.crosstalk_probability, 0.0);
  ASSERT_EQ(m.sonar.mounts.size(), 8u);
  EXPECT_EQ(m.sonar.num_groups(), 2);
  for (int i = 0; i < 8; ++i) {
    const robot::SonarMount& s = m.sonar.mounts[i];
    EXPECT_EQ(s.index, i);
    EXPECT_EQ(s.group, i % 2);
    // A ring of radius 0.15 m, sonar i at i * 45 deg (positions rounded to 1 mm in the file).
    const double th = i * 45 * kDeg;
    EXPECT_NEAR(AngleDiff(s.pose.theta, th), 0.0, 1e-12) << "sonar " << i;
    EXPECT_GE(s.pose.theta, -M_PI);
    EXPECT_LT(s.pose.theta, M_PI);
    EXPECT_NEAR(s.pose.x, 0.15 * std::cos(th), 1e-3) << "sonar " << i;
    EXPECT_NEAR(s.pose.y, 0.15 * std::sin(th), 1e-3) << "sonar " << i;
  }
  EXPECT_FALSE(m.laser.has_value());
}

TEST(LoadRobotModelTest, ReferenceModelHasTheUrgLaser) {
  const auto r = LoadRobotModel(ConfigPath("reference.yaml"));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->name, "reference");
  ASSERT_EQ(r->sonar.mounts.size(), 8u);
  ASSERT_TRUE(r->laser.has_value());
  const robot::LaserMount& l = *r->laser;
  EXPECT_EQ(l.preset, "urg-04lx");
  EXPECT_DOUBLE_EQ(l.pose.x, 0.05);
  EXPECT_DOUBLE_EQ(l.pose.y, 0.0);
  EXPECT_DOUBLE_EQ(l.pose.theta, 0.0);
  const sensors::LaserModelOptions urg = *sensors::LaserPreset("urg-04lx");
  EXPECT_EQ(l.model.num_beams, urg.num_beams);
  EXPECT_EQ(l.model.angle_min_rad, urg.angle_min_rad);
  EXPECT_EQ(l.model.angle_increment_rad, urg.angle_increment_rad);
  EXPECT_EQ(l.model.range_max_m, urg.range_max_m);
  EXPECT_EQ(l.model.range_noise_std_m, urg.range_noise_std_m);
  EXPECT_EQ(l.model.rate_hz, urg.rate_hz);
  // Apart from the laser, the reference robot is the default platform.
  const auto d = LoadRobotModel(ConfigPath("default.yaml"));
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(r->kinematics.baseline_m, d->kinematics.baseline_m);
  EXPECT_EQ(r->radius_m, d->radius_m);
}

TEST(LoadRobotModelTest, SmallestValidModelFromTheReadme) {
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  const std::string path = dir.Write("tiny.yaml", R"(format_version: 1
name: tiny
radius_m: 0.1
kinematics: {wheel_radius_left_m: 0.03, wheel_radius_right_m: 0.03, baseline_m: 0.15, ticks_per_revolution: 360}
limits: {max_v_mps: 0.3, max_omega_radps: 1.5, max_accel_mps2: 0.5, max_alpha_radps2: 2.0}
sonar:
  mounts:
    - {index: 0, x_m: 0.1, y_m: 0.0, theta_deg: 0}
laser: ~
)");
  const auto r = LoadRobotModel(path);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->kinematics.ticks_per_revolution, 360);
  EXPECT_EQ(r->sonar.mounts.size(), 1u);
  EXPECT_EQ(r->sonar.num_groups(), 1);
  EXPECT_FALSE(r->laser.has_value());  // `laser: ~` counts as absent
  EXPECT_DOUBLE_EQ(r->sonar.model.max_range_m, sensors::SonarModelOptions().max_range_m);
}

TEST(LoadRobotModelTest, LaserOverridesAndHeading) {
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  std::string text = ReadText(ConfigPath("reference.yaml"));
  text = ReplaceOnce(text, "preset: urg-04lx", "preset: rplidar");
  text = ReplaceOnce(text, "  theta_deg: 0\n", "  theta_deg: 90\n  rate_hz: 7.5\n  range_noise_std_m: 0.03\n");
  const auto r = LoadRobotModel(dir.Write("r.yaml", text));
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_TRUE(r->laser.has_value());
  EXPECT_EQ(r->laser->model.num_beams, 360);
  EXPECT_DOUBLE_EQ(r->laser->model.rate_hz, 7.5);
  EXPECT_DOUBLE_EQ(r->laser->model.range_noise_std_m, 0.03);
  EXPECT_NEAR(r->laser->pose.theta, M_PI / 2, 1e-12);
}

// One broken variant of a shipped file.
struct BadCase {
  const char* what;
  const char* base;  // default.yaml or reference.yaml
  const char* from;
  const char* to;
  std::vector<const char*> expect;  // substrings of the error besides the path
};

class BadRobotModelTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadRobotModelTest, ErrorNamesTheFileAndTheKey) {
  const BadCase& c = GetParam();
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  const std::string text = ReplaceOnce(ReadText(ConfigPath(c.base)), c.from, c.to);
  const std::string path = dir.Write(std::string(c.what) + ".yaml", text);
  const auto r = LoadRobotModel(path);
  ASSERT_FALSE(r.ok()) << c.what;
  EXPECT_EQ(r.error().rfind(path + ": ", 0), 0u) << r.error();
  for (const char* e : c.expect) EXPECT_TRUE(Contains(r.error(), e)) << "want '" << e << "' in: " << r.error();
}

INSTANTIATE_TEST_SUITE_P(
    AllKinds, BadRobotModelTest,
    ::testing::Values(
        BadCase{"unknown_top_key", "default.yaml", "radius_m: 0.17\n", "radius_m: 0.17\ncolour: red\n",
                {"unknown key 'colour'"}},
        BadCase{"unknown_nested_key", "default.yaml", "  baseline_m: 0.30\n", "  baseline_m: 0.30\n  track_m: 0.3\n",
                {"kinematics: unknown key 'track_m'"}},
        BadCase{"unknown_mount_key", "default.yaml", "theta_deg: 45, group: 1}", "theta_deg: 45, group: 1, gain: 2}",
                {"sonar.mounts[1]: unknown key 'gain'"}},
        BadCase{"missing_top_key", "default.yaml", "radius_m: 0.17\n", "", {"radius_m: missing required key"}},
        BadCase{"missing_nested_key", "default.yaml", "  max_alpha_radps2: 4.0\n", "",
                {"limits.max_alpha_radps2: missing required key"}},
        BadCase{"missing_mount_key", "default.yaml", "{index: 3, x_m: -0.106, y_m: 0.106, theta_deg: 135, group: 1}",
                "{index: 3, x_m: -0.106, y_m: 0.106, group: 1}", {"sonar.mounts[3].theta_deg: missing required key"}},
        BadCase{"missing_block", "default.yaml",
                "limits:\n  max_v_mps: 0.5\n  max_omega_radps: 2.0\n  max_accel_mps2: 1.0\n  max_alpha_radps2: 4.0\n",
                "", {"limits: expected a mapping"}},
        BadCase{"wrong_type", "default.yaml", "radius_m: 0.17", "radius_m: big",
                {"radius_m: wrong type for value 'big'"}},
        BadCase{"wrong_type_int", "default.yaml", "ticks_per_revolution: 1200", "ticks_per_revolution: 1200.5",
                {"kinematics.ticks_per_revolution: wrong type"}},
        BadCase{"wrong_type_mount", "default.yaml", "theta_deg: 45,", "theta_deg: northeast,",
                {"sonar.mounts[1].theta_deg: wrong type for value 'northeast'"}},
        BadCase{"duplicate_sonar_index", "default.yaml", "{index: 5,", "{index: 2,",
                {"sonar.mounts[5]", "duplicate sonar index 2"}},
        BadCase{"bad_laser_preset", "reference.yaml", "preset: urg-04lx", "preset: velodyne",
                {"laser.preset", "unknown laser preset 'velodyne'"}},
        BadCase{"bad_format_version", "default.yaml", "format_version: 1", "format_version: 2",
                {"format_version", "unsupported version 2"}},
        BadCase{"negative_radius", "default.yaml", "radius_m: 0.17", "radius_m: -0.17", {"radius_m", "positive"}},
        BadCase{"zero_ticks", "default.yaml", "ticks_per_revolution: 1200", "ticks_per_revolution: 0",
                {"kinematics.ticks_per_revolution", "positive"}},
        BadCase{"bad_probability", "default.yaml", "dropout_probability: 0.002", "dropout_probability: 1.5",
                {"sonar", "probabilities must be in [0, 1]"}},
        BadCase{"bad_half_angle", "default.yaml", "half_angle_deg: 15", "half_angle_deg: 95",
                {"sonar.half_angle_deg", "(0, 90)"}},
        BadCase{"bad_ranges", "default.yaml", "max_range_m: 4.0", "max_range_m: 0.01", {"sonar.max_range_m"}},
        BadCase{"negative_group", "default.yaml", "theta_deg: 90, group: 0}", "theta_deg: 90, group: -1}",
                {"sonar.mounts[2].group", ">= 0"}},
        BadCase{"empty_mounts", "default.yaml", "  mounts:\n", "  mounts: []\n  old_mounts:\n",
                {"sonar.mounts: expected a non-empty list"}},
        BadCase{"syntax_error", "default.yaml", "radius_m: 0.17", "radius_m: [0.17", {"syntax error"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.what); });

TEST(LoadRobotModelTest, MissingFileNamesThePath) {
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  const std::string path = dir.Path("absent.yaml");
  const auto r = LoadRobotModel(path);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(Contains(r.error(), path)) << r.error();
}

TEST(LoadRobotModelTest, AllProblemsAreReportedAtOnce) {
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  std::string text = ReadText(ConfigPath("default.yaml"));
  text = ReplaceOnce(text, "radius_m: 0.17", "radius_m: big");
  text = ReplaceOnce(text, "  baseline_m: 0.30\n", "");
  text = ReplaceOnce(text, "{index: 7,", "{index: 0,");
  const auto r = LoadRobotModel(dir.Write("many.yaml", text));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(Contains(r.error(), "radius_m: wrong type")) << r.error();
  EXPECT_TRUE(Contains(r.error(), "kinematics.baseline_m: missing required key")) << r.error();
  EXPECT_TRUE(Contains(r.error(), "duplicate sonar index 0")) << r.error();
}

TEST(LoadRobotModelTest, BadPresetDoesNotAlsoRejectValidLaserKeys) {
  // With an unknown preset the remaining laser keys are still legal keys: the only
  // complaint should be the preset, not "unknown key 'rate_hz'" for a documented key.
  const ScratchDir dir("sonarfleet_robot_model_io_test_");
  std::string text = ReadText(ConfigPath("reference.yaml"));
  text = ReplaceOnce(text, "preset: urg-04lx", "preset: velodyne");
  text = ReplaceOnce(text, "  theta_deg: 0\n", "  theta_deg: 0\n  rate_hz: 7.5\n");
  const auto r = LoadRobotModel(dir.Write("preset.yaml", text));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(Contains(r.error(), "unknown laser preset 'velodyne'")) << r.error();
  EXPECT_FALSE(Contains(r.error(), "unknown key 'rate_hz'")) << r.error();
}

TEST(ReadPoseDegTest, ReadsDegreesAndNormalizes) {
  YamlErrors errors("w.yaml");
  geometry::Pose2 p;
  ASSERT_TRUE(ReadPoseDeg(YAML::Load("[1.5, -2, 90]"), "robots[0].pose", &p, &errors));
  EXPECT_EQ(p.x, 1.5);
  EXPECT_EQ(p.y, -2.0);
  EXPECT_NEAR(p.theta, M_PI / 2, 1e-12);
  ASSERT_TRUE(ReadPoseDeg(YAML::Load("[0, 0, 270]"), "robots[1].pose", &p, &errors));
  EXPECT_NEAR(p.theta, -M_PI / 2, 1e-12);
  EXPECT_TRUE(errors.empty());
  EXPECT_FALSE(ReadPoseDeg(YAML::Load("[0, 0]"), "robots[2].pose", &p, &errors));
  EXPECT_EQ(errors.ToString(), "w.yaml: robots[2].pose: expected a list of 3 numbers");
}

TEST(ReadTrueOffsetsTest, ReadsPercentagesAndSonarDeltas) {
  YamlErrors errors("w.yaml");
  const YAML::Node n = YAML::Load(
      "{wheel_radius_left_pct: 1.5, baseline_pct: -2, sonars: [{index: 3, dx_m: 0.01, dtheta_deg: 4}, {index: 0}]}");
  const robot::TrueOffsets t = ReadTrueOffsets(n, "robots[0].true", &errors);
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(t.wheel_radius_left_pct, 1.5);
  EXPECT_EQ(t.wheel_radius_right_pct, 0.0);
  EXPECT_EQ(t.baseline_pct, -2.0);
  ASSERT_EQ(t.sonars.size(), 2u);
  EXPECT_EQ(t.sonars[0].index, 3);
  EXPECT_EQ(t.sonars[0].delta.x, 0.01);
  EXPECT_EQ(t.sonars[0].delta.y, 0.0);
  EXPECT_NEAR(t.sonars[0].delta.theta, 4 * kDeg, 1e-12);
  EXPECT_EQ(t.sonars[1].index, 0);
  EXPECT_EQ(t.sonars[1].delta.ToVector(), Eigen::Vector3d::Zero());
}

TEST(ReadTrueOffsetsTest, ErrorsNameThePath) {
  YamlErrors errors("w.yaml");
  ReadTrueOffsets(YAML::Load("{baseline_pc: 1, sonars: [{dx_m: 0.1}]}"), "robots[4].true", &errors);
  const std::string s = errors.ToString();
  EXPECT_TRUE(Contains(s, "w.yaml: robots[4].true: unknown key 'baseline_pc'")) << s;
  EXPECT_TRUE(Contains(s, "w.yaml: robots[4].true.sonars[0].index: missing required key")) << s;
  YamlErrors e2("w.yaml");
  ReadTrueOffsets(YAML::Load("{sonars: 3}"), "robots[5].true", &e2);
  EXPECT_EQ(e2.ToString(), "w.yaml: robots[5].true.sonars: expected a list");
}

}  // namespace
}  // namespace sonarfleet::io
