// calibration_t <-> calibration record: round trip through the wire format, and
// malformed messages rejected with the field named.
#include "core/bridge/calibration_conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/bridge/channels.h"
#include "core/common/testing/sample_calibration.h"

namespace sonarfleet::bridge {
namespace {

io::RobotCalibrationRecord Sample() { return testing_support::SampleCalibration({0, 1, 2, 3, 4, 5, 6, 7}); }

[[gnu::noinline]] calibration_t WireRoundTrip(const calibration_t& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  calibration_t out;
  EXPECT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return out;
}

TEST(CalibrationConversionsTest, RoundTripThroughTheWire) {
  const io::RobotCalibrationRecord c = Sample();
  const calibration_t m = WireRoundTrip(ToLcm(c, 42));
  EXPECT_EQ(m.utime, 42);
  EXPECT_EQ(m.auth.key_id, auth_t::KEY_UNSIGNED);
  EXPECT_EQ(m.num_sonars, 8);
  const auto r = FromLcm(m);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->robot_id, "ref");
  EXPECT_EQ(r->model, "reference");
  EXPECT_EQ(r->calibrated_utime, c.calibrated_utime);
  EXPECT_EQ(r->description, c.description);
  ASSERT_TRUE(r->kinematics.has_value());
  EXPECT_EQ(r->kinematics->wheel_radius_left_m, c.kinematics->wheel_radius_left_m);
  EXPECT_EQ(r->kinematics->baseline_m, c.kinematics->baseline_m);
  EXPECT_EQ(r->kinematics->std_wheel_radius_right_m, c.kinematics->std_wheel_radius_right_m);
  EXPECT_EQ(r->kinematics->covariance, c.kinematics->covariance);
  EXPECT_EQ(r->kinematics->residual_rms_m, c.kinematics->residual_rms_m);
  ASSERT_EQ(r->sonars.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r->sonars[i].index, i);
    EXPECT_DOUBLE_EQ(r->sonars[i].pose.x, c.sonars[i].pose.x);
    EXPECT_DOUBLE_EQ(r->sonars[i].pose.theta, c.sonars[i].pose.theta);
    EXPECT_EQ(r->sonars[i].std_x_m, c.sonars[i].std_x_m);
    EXPECT_EQ(r->sonars[i].num_measurements, c.sonars[i].num_measurements);
  }
  // Without kinematics: zero sizes on the wire, absent again after.
  io::RobotCalibrationRecord s = Sample();
  s.kinematics.reset();
  const auto back = FromLcm(WireRoundTrip(ToLcm(s, 1)));
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_FALSE(back->kinematics.has_value());
  EXPECT_EQ(back->sonars.size(), 8u);
  EXPECT_STREQ(channels::kCalibrationUpload, "UPLOAD_CALIBRATION");
}

TEST(CalibrationConversionsTest, RejectsMalformedMessagesNamingTheField) {
  const calibration_t good = ToLcm(Sample(), 1);
  auto expect = [](const calibration_t& m, const std::string& what) {
    const auto r = FromLcm(m);
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_NE(r.error().find(what), std::string::npos) << r.error();
  };
  calibration_t m = good;
  m.baseline_m = std::numeric_limits<double>::quiet_NaN();
  expect(m, "baseline_m");
  m = good;
  m.wheel_radius_left_m = -0.04;
  expect(m, "wheel_radius_left_m");
  m = good;
  m.num_sonars = 7;
  expect(m, "num_sonars");
  m = good;
  m.sonars[3].index = 2;
  expect(m, "sonars[3].index: duplicate");
  m = good;
  m.sonars[1].pose.x_m = std::numeric_limits<double>::infinity();
  expect(m, "sonars[1]: non-finite");
  m = good;
  m.sonars[0].range_scale = 1.01;
  expect(m, "range correction");
  m = good;
  m.robot_id = "";
  expect(m, "robot_id");
  m = good;
  m.covariance[4] = std::numeric_limits<double>::quiet_NaN();
  expect(m, "non-finite kinematic");
}

}  // namespace
}  // namespace sonarfleet::bridge
