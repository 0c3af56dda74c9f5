#include "core/io/calibration_io.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "core/io/yaml_reader.h"

namespace sonarfleet::io {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Reads a finite number; reports NaN/inf.
bool Finite(YamlMap& m, const std::string& key, double* out, bool required = true) {
  const bool ok = required ? m.Required(key, out) : m.Optional(key, out);
  if (ok && !std::isfinite(*out)) {
    m.errors()->Add(m.PathOf(key), "must be a finite number");
    return false;
  }
  return ok;
}

void ReadKinematics(YamlMap& m, KinematicsCalibrationRecord* k) {
  Finite(m, "wheel_radius_left_m", &k->wheel_radius_left_m);
  Finite(m, "wheel_radius_right_m", &k->wheel_radius_right_m);
  Finite(m, "baseline_m", &k->baseline_m);
  Finite(m, "std_wheel_radius_left_m", &k->std_wheel_radius_left_m);
  Finite(m, "std_wheel_radius_right_m", &k->std_wheel_radius_right_m);
  Finite(m, "std_baseline_m", &k->std_baseline_m);
  Finite(m, "residual_rms_m", &k->residual_rms_m, false);
  if (k->wheel_radius_left_m <= 0 || k->wheel_radius_right_m <= 0 || k->baseline_m <= 0) {
    m.errors()->Add(m.PathOf(""), "wheel radii and baseline must be positive");
  }
  if (m.Has("covariance")) {
    std::vector<double> v;
    if (ReadVector(m.Child("covariance"), m.PathOf("covariance"), 9, &v, m.errors())) {
      for (int i = 0; i < 9; ++i) {
        if (!std::isfinite(v[i])) m.errors()->Add(m.PathOf("covariance"), "must be finite numbers");
        k->covariance(i / 3, i % 3) = v[i];
      }
    }
  } else {
    m.Child("covariance");
    k->covariance.diagonal() << k->std_wheel_radius_left_m * k->std_wheel_radius_left_m,
        k->std_wheel_radius_right_m * k->std_wheel_radius_right_m, k->std_baseline_m * k->std_baseline_m;
  }
}

void ReadSonars(YamlMap& m, std::vector<SonarCalibrationRecord>* out) {
  const YAML::Node list = m.Child("sonars");
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) {
    m.errors()->Add(m.PathOf("sonars"), "expected a list");
    return;
  }
  std::set<int> seen;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = m.PathOf("sonars") + "[" + std::to_string(i) + "]";
    YamlMap s(list[i], path, m.errors());
    SonarCalibrationRecord r;
    double theta_deg = 0.0, std_theta_deg = 0.0;
    s.Required("index", &r.index);
    Finite(s, "x_m", &r.pose.x);
    Finite(s, "y_m", &r.pose.y);
    Finite(s, "theta_deg", &theta_deg);
    Finite(s, "std_x_m", &r.std_x_m);
    Finite(s, "std_y_m", &r.std_y_m);
    Finite(s, "std_theta_deg", &std_theta_deg);
    s.Optional("num_measurements", &r.num_measurements);
    Finite(s, "rms_error_m", &r.rms_error_m, false);
    r.pose.theta = geometry::NormalizeAngle(theta_deg * kDeg);
    r.std_theta_rad = std_theta_deg * kDeg;
    if (!seen.insert(r.index).second) s.errors()->Add(path, "duplicate sonar index " + std::to_string(r.index));
    if (r.std_x_m < 0 || r.std_y_m < 0 || r.std_theta_rad < 0) s.errors()->Add(path, "standard deviations must be >= 0");
    out->push_back(r);
  }
}

}  // namespace

Status SaveCalibration(const std::string& path, const RobotCalibrationRecord& c) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Failure(path + ": cannot write");
  std::fprintf(f, "# sonarfleet robot calibration (core/io/calibration_io.h); written by calibration-rig calibrate\n");
  std::fprintf(f, "format_version: %d\n", kCalibrationFormatVersion);
  YAML::Emitter id, model, desc;
  id << YAML::DoubleQuoted << c.robot_id;
  model << YAML::DoubleQuoted << c.model;
  desc << YAML::DoubleQuoted << c.description;
  std::fprintf(f, "robot_id: %s\nmodel: %s\ncalibrated_utime: %lld\ndescription: %s\n", id.c_str(), model.c_str(),
               static_cast<long long>(c.calibrated_utime), desc.c_str());
  if (c.kinematics) {
    const KinematicsCalibrationRecord& k = *c.kinematics;
    std::fprintf(f,
                 "kinematics:\n  wheel_radius_left_m: %.9g\n  wheel_radius_right_m: %.9g\n  baseline_m: %.9g\n"
                 "  std_wheel_radius_left_m: %.4g\n  std_wheel_radius_right_m: %.4g\n  std_baseline_m: %.4g\n"
                 "  covariance: [",
                 k.wheel_radius_left_m, k.wheel_radius_right_m, k.baseline_m, k.std_wheel_radius_left_m,
                 k.std_wheel_radius_right_m, k.std_baseline_m);
    for (int i = 0; i < 9; ++i) std::fprintf(f, "%s%.6g", i ? ", " : "", k.covariance(i / 3, i % 3));
    std::fprintf(f, "]\n  residual_rms_m: %.6g\n", k.residual_rms_m);
  }
  std::fprintf(f, "sonars:%s\n", c.sonars.empty() ? " []" : "");
  for (const SonarCalibrationRecord& s : c.sonars) {
    std::fprintf(f,
                 "  - {index: %d, x_m: %.6f, y_m: %.6f, theta_deg: %.5f, std_x_m: %.4g, std_y_m: %.4g, "
                 "std_theta_deg: %.4g, num_measurements: %d, rms_error_m: %.4g}\n",
                 s.index, s.pose.x, s.pose.y, s.pose.theta / kDeg, s.std_x_m, s.std_y_m, s.std_theta_rad / kDeg,
                 s.num_measurements, s.rms_error_m);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return Status::Failure(path + ": write failed");
  return OkStatus();
}

Result<RobotCalibrationRecord> LoadCalibration(const std::string& path) {
  using R = Result<RobotCalibrationRecord>;
  auto root = LoadYamlFile(path);
  if (!root) return R::Failure(root.error());
  YamlErrors errors(path);
  RobotCalibrationRecord c;
  {
    YamlMap m(*root, "", &errors);
    int version = 0;
    if (m.Required("format_version", &version) && version != kCalibrationFormatVersion) {
      errors.Add("format_version", "unsupported version " + std::to_string(version) + " (this build reads " +
                                       std::to_string(kCalibrationFormatVersion) + ")");
    }
    m.Required("robot_id", &c.robot_id);
    m.Required("model", &c.model);
    m.Optional("calibrated_utime", &c.calibrated_utime);
    m.Optional("description", &c.description);
    if (m.Has("kinematics")) {
      YamlMap k(m.Child("kinematics"), "kinematics", &errors);
      c.kinematics.emplace();
      ReadKinematics(k, &*c.kinematics);
    } else {
      m.Child("kinematics");
    }
    ReadSonars(m, &c.sonars);
  }
  if (!errors.empty()) return R::Failure(errors.ToString());
  return c;
}

Result<robot::RobotModel> ApplyCalibration(const robot::RobotModel& model, const RobotCalibrationRecord& c) {
  using R = Result<robot::RobotModel>;
  if (!c.model.empty() && c.model != model.name) {
    return R::Failure("calibration of robot '" + c.robot_id + "' is for model '" + c.model + "', not '" + model.name + "'");
  }
  robot::RobotModel out = model;
  if (c.kinematics) {
    out.kinematics.wheel_radius_left_m = c.kinematics->wheel_radius_left_m;
    out.kinematics.wheel_radius_right_m = c.kinematics->wheel_radius_right_m;
    out.kinematics.baseline_m = c.kinematics->baseline_m;
  }
  for (const SonarCalibrationRecord& s : c.sonars) {
    bool found = false;
    for (robot::SonarMount& m : out.sonar.mounts) {
      if (m.index != s.index) continue;
      m.pose = s.pose;
      found = true;
    }
    if (!found) {
      return R::Failure("calibration of robot '" + c.robot_id + "' has sonar " + std::to_string(s.index) +
                        " but model '" + model.name + "' has no such sonar");
    }
  }
  return out;
}

}  // namespace sonarfleet::io
