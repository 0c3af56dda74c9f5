#include "agents/node/agent_calibration.h"

#include <cmath>
#include <cstdio>

namespace sonarfleet::agents {

namespace {

CalibrationCheck Refuse(const std::string& reason, const std::string& detail) {
  CalibrationCheck c;
  c.reason = reason;
  c.detail = detail;
  return c;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

}  // namespace

CalibrationCheck CheckCalibration(const robot::RobotModel& nominal, const std::string& robot_id,
                                  const io::RobotCalibrationRecord& c, const CalibrationLimits& limits) {
  if (c.robot_id != robot_id) return Refuse("wrong_robot", "calibration of robot '" + c.robot_id + "', this is '" + robot_id + "'");
  if (!c.model.empty() && c.model != nominal.name)
    return Refuse("wrong_model", "calibration for model '" + c.model + "', this robot is a '" + nominal.name + "'");
  if (c.kinematics) {
    const auto& k = *c.kinematics;
    const struct {
      const char* name;
      double value, nominal_value;
    } fields[] = {{"wheel_radius_left_m", k.wheel_radius_left_m, nominal.kinematics.wheel_radius_left_m},
                  {"wheel_radius_right_m", k.wheel_radius_right_m, nominal.kinematics.wheel_radius_right_m},
                  {"baseline_m", k.baseline_m, nominal.kinematics.baseline_m}};
    for (const auto& f : fields) {
      if (!std::isfinite(f.value)) return Refuse("not_finite", std::string("kinematics.") + f.name + " is not finite");
      if (!(std::abs(f.value / f.nominal_value - 1.0) <= limits.max_kinematics_fraction))
        return Refuse("out_of_range", std::string("kinematics.") + f.name + " = " + Num(f.value) + " m is more than " +
                                          Num(100 * limits.max_kinematics_fraction) + " % from the nominal " +
                                          Num(f.nominal_value) + " m");
    }
  }
  for (const auto& s : c.sonars) {
    const std::string where = "sonars[index " + std::to_string(s.index) + "]";
    if (!std::isfinite(s.pose.x) || !std::isfinite(s.pose.y) || !std::isfinite(s.pose.theta))
      return Refuse("not_finite", where + ": pose is not finite");
    const robot::SonarMount* mount = nullptr;
    for (const auto& m : nominal.sonar.mounts)
      if (m.index == s.index) mount = &m;
    if (mount == nullptr)
      return Refuse("unknown_sonar", where + ": model '" + nominal.name + "' has no such sonar");
    const geometry::Pose2 d = geometry::Between(mount->pose, s.pose);
    const double offset = std::hypot(s.pose.x - mount->pose.x, s.pose.y - mount->pose.y);
    if (offset > limits.max_mount_offset_m || std::abs(d.theta) > limits.max_mount_angle_rad)
      return Refuse("out_of_range", where + ": " + Num(offset * 100) + " cm / " + Num(d.theta * 180 / M_PI) +
                                        " deg from the nominal mount (limits " +
                                        Num(limits.max_mount_offset_m * 100) + " cm / " +
                                        Num(limits.max_mount_angle_rad * 180 / M_PI) + " deg)");
  }
  auto model = io::ApplyCalibration(nominal, c);
  if (!model) return Refuse("wrong_model", model.error());
  CalibrationCheck ok;
  ok.ok = true;
  ok.model = std::move(*model);
  return ok;
}

kinematics::Twist TwistForNominalDriver(const kinematics::DiffDriveParams& nominal,
                                        const kinematics::DiffDriveParams& calibrated, const kinematics::Twist& twist) {
  return kinematics::ToTwist(nominal, kinematics::ToWheelSpeeds(calibrated, twist));
}

kinematics::Twist TwistFromNominalDriver(const kinematics::DiffDriveParams& nominal,
                                         const kinematics::DiffDriveParams& calibrated, const kinematics::Twist& reported) {
  return kinematics::ToTwist(calibrated, kinematics::ToWheelSpeeds(nominal, reported));
}

bool SameCalibratedParameters(const robot::RobotModel& a, const robot::RobotModel& b) {
  const auto& ka = a.kinematics;
  const auto& kb = b.kinematics;
  if (ka.wheel_radius_left_m != kb.wheel_radius_left_m || ka.wheel_radius_right_m != kb.wheel_radius_right_m ||
      ka.baseline_m != kb.baseline_m || ka.ticks_per_revolution != kb.ticks_per_revolution)
    return false;
  if (a.sonar.mounts.size() != b.sonar.mounts.size()) return false;
  for (size_t i = 0; i < a.sonar.mounts.size(); ++i) {
    const auto& ma = a.sonar.mounts[i];
    const auto& mb = b.sonar.mounts[i];
    if (ma.index != mb.index || ma.pose.x != mb.pose.x || ma.pose.y != mb.pose.y || ma.pose.theta != mb.pose.theta)
      return false;
  }
  return true;
}

}  // namespace sonarfleet::agents
