#include "core/io/robot_model_io.h"

#include <cmath>
#include <set>

namespace sonarfleet::io {

namespace {

constexpr double kDeg = M_PI / 180.0;

void ReadKinematics(YamlMap& m, kinematics::DiffDriveParams* k) {
  m.Required("wheel_radius_left_m", &k->wheel_radius_left_m);
  m.Required("wheel_radius_right_m", &k->wheel_radius_right_m);
  m.Required("baseline_m", &k->baseline_m);
  m.Required("ticks_per_revolution", &k->ticks_per_revolution);
  if (k->wheel_radius_left_m <= 0 || k->wheel_radius_right_m <= 0 || k->baseline_m <= 0)
    m.errors()->Add(m.PathOf(""), "wheel radii and baseline must be positive");
  if (k->ticks_per_revolution <= 0) m.errors()->Add(m.PathOf("ticks_per_revolution"), "must be positive");
}

void ReadLimits(YamlMap& m, kinematics::MotionLimits* l) {
  m.Required("max_v_mps", &l->max_v_mps);
  m.Required("max_omega_radps", &l->max_omega_radps);
  m.Required("max_accel_mps2", &l->max_accel_mps2);
  m.Required("max_alpha_radps2", &l->max_alpha_radps2);
  if (l->max_v_mps <= 0 || l->max_omega_radps <= 0 || l->max_accel_mps2 <= 0 || l->max_alpha_radps2 <= 0)
    m.errors()->Add(m.PathOf(""), "limits must be positive");
}

void ReadDeg(YamlMap& m, const std::string& key, double* rad) {
  double deg = *rad / kDeg;
  if (m.Optional(key, &deg)) *rad = deg * kDeg;
}

void ReadSonar(YamlMap& m, robot::SonarRing* ring) {
  sensors::SonarModelOptions& o = ring->model;
  ReadDeg(m, "half_angle_deg", &o.half_angle_rad);
  ReadDeg(m, "critical_angle_deg", &o.critical_angle_rad);
  m.Optional("min_range_m", &o.min_range_m);
  m.Optional("max_range_m", &o.max_range_m);
  m.Optional("rays_per_cone", &o.rays_per_cone);
  m.Optional("range_noise_std_m", &o.range_noise_std_m);
  m.Optional("range_noise_std_per_m", &o.range_noise_std_per_m);
  m.Optional("dropout_probability", &o.dropout_probability);
  m.Optional("dropout_probability_per_m", &o.dropout_probability_per_m);
  m.Optional("outlier_short_probability", &o.outlier_short_probability);
  m.Optional("outlier_long_probability", &o.outlier_long_probability);
  m.Optional("late_echo_probability", &o.late_echo_probability);
  m.Optional("late_echo_max_extra_fraction", &o.late_echo_max_extra_fraction);
  m.Optional("group_period_s", &ring->group_period_s);
  m.Optional("crosstalk_probability", &ring->crosstalk_probability);
  if (o.min_range_m < 0 || o.max_range_m <= o.min_range_m) m.errors()->Add(m.PathOf("max_range_m"), "need 0 <= min_range_m < max_range_m");
  if (o.half_angle_rad <= 0 || o.half_angle_rad >= M_PI / 2) m.errors()->Add(m.PathOf("half_angle_deg"), "must be in (0, 90)");
  if (o.rays_per_cone < 1) m.errors()->Add(m.PathOf("rays_per_cone"), "must be >= 1");
  if (ring->group_period_s <= 0) m.errors()->Add(m.PathOf("group_period_s"), "must be positive");
  for (double p : {o.dropout_probability, o.late_echo_probability, ring->crosstalk_probability,
                   o.outlier_short_probability, o.outlier_long_probability,
                   o.dropout_probability + o.dropout_probability_per_m * o.max_range_m,
                   o.outlier_short_probability + o.outlier_long_probability})
    if (!(p >= 0 && p <= 1)) m.errors()->Add(m.PathOf(""), "probabilities must be in [0, 1]");
  if (o.range_noise_std_m < 0 || o.range_noise_std_per_m < 0 || o.dropout_probability_per_m < 0)
    m.errors()->Add(m.PathOf(""), "noise and per-metre rates must be >= 0");
  const YAML::Node mounts = m.Child("mounts");
  if (!mounts.IsSequence() || mounts.size() == 0) {
    m.errors()->Add(m.PathOf("mounts"), "expected a non-empty list of sonar mounts");
    return;
  }
  std::set<int> seen;
  for (size_t i = 0; i < mounts.size(); ++i) {
    const std::string path = m.PathOf("mounts") + "[" + std::to_string(i) + "]";
    YamlMap s(mounts[i], path, m.errors());
    robot::SonarMount mount;
    double theta_deg = 0;
    s.Required("index", &mount.index);
    s.Required("x_m", &mount.pose.x);
    s.Required("y_m", &mount.pose.y);
    s.Required("theta_deg", &theta_deg);
    s.Optional("group", &mount.group);
    mount.pose.theta = geometry::NormalizeAngle(theta_deg * kDeg);
    if (!seen.insert(mount.index).second) s.errors()->Add(path, "duplicate sonar index " + std::to_string(mount.index));
    if (mount.group < 0) s.errors()->Add(s.PathOf("group"), "must be >= 0");
    ring->mounts.push_back(mount);
  }
}

void ReadLaser(YamlMap& m, robot::LaserMount* laser) {
  double theta_deg = 0;
  m.Required("preset", &laser->preset);
  m.Required("x_m", &laser->pose.x);
  m.Required("y_m", &laser->pose.y);
  m.Optional("theta_deg", &theta_deg);
  laser->pose.theta = theta_deg * kDeg;
  auto preset = sensors::LaserPreset(laser->preset);
  if (!preset) {
    m.errors()->Add(m.PathOf("preset"), "unknown laser preset '" + laser->preset + "' (urg-04lx, rplidar)");
  } else {
    laser->model = *preset;
  }
  // Read the overrides even after a bad preset, so they are not also reported as unknown.
  m.Optional("range_noise_std_m", &laser->model.range_noise_std_m);
  m.Optional("rate_hz", &laser->model.rate_hz);
  if (laser->model.rate_hz <= 0) m.errors()->Add(m.PathOf("rate_hz"), "must be positive");
  if (laser->model.range_noise_std_m < 0) m.errors()->Add(m.PathOf("range_noise_std_m"), "must be >= 0");
}

void ReadModel(const YAML::Node& root, robot::RobotModel* model, YamlErrors* errors) {
  YamlMap m(root, "", errors);
  int version = 0;
  if (m.Required("format_version", &version) && version != kRobotModelFormatVersion)
    errors->Add("format_version", "unsupported version " + std::to_string(version) + " (this build reads " +
                                      std::to_string(kRobotModelFormatVersion) + ")");
  m.Required("name", &model->name);
  m.Required("radius_m", &model->radius_m);
  if (model->radius_m <= 0) errors->Add("radius_m", "must be positive");
  m.Optional("slip_std_fraction", &model->slip_std_fraction);
  { YamlMap k(m.Child("kinematics"), "kinematics", errors); ReadKinematics(k, &model->kinematics); }
  { YamlMap l(m.Child("limits"), "limits", errors); ReadLimits(l, &model->limits); }
  { YamlMap s(m.Child("sonar"), "sonar", errors); ReadSonar(s, &model->sonar); }
  if (m.Has("laser")) {
    YamlMap l(m.Child("laser"), "laser", errors);
    model->laser.emplace();
    ReadLaser(l, &*model->laser);
  } else {
    m.Child("laser");
  }
}

}  // namespace

bool ReadPoseDeg(const YAML::Node& node, const std::string& path, geometry::Pose2* pose, YamlErrors* errors) {
  std::vector<double> v;
  if (!ReadVector(node, path, 3, &v, errors)) return false;
  *pose = {v[0], v[1], geometry::NormalizeAngle(v[2] * kDeg)};
  return true;
}

robot::TrueOffsets ReadTrueOffsets(const YAML::Node& node, const std::string& path, YamlErrors* errors) {
  robot::TrueOffsets t;
  YamlMap m(node, path, errors);
  m.Optional("wheel_radius_left_pct", &t.wheel_radius_left_pct);
  m.Optional("wheel_radius_right_pct", &t.wheel_radius_right_pct);
  m.Optional("baseline_pct", &t.baseline_pct);
  const YAML::Node sonars = m.Child("sonars");
  if (sonars.IsDefined() && !sonars.IsNull()) {
    if (!sonars.IsSequence()) {
      errors->Add(m.PathOf("sonars"), "expected a list");
      return t;
    }
    for (size_t i = 0; i < sonars.size(); ++i) {
      YamlMap s(sonars[i], m.PathOf("sonars") + "[" + std::to_string(i) + "]", errors);
      robot::TrueOffsets::Sonar so;
      double dtheta_deg = 0;
      s.Required("index", &so.index);
      s.Optional("dx_m", &so.delta.x);
      s.Optional("dy_m", &so.delta.y);
      s.Optional("dtheta_deg", &dtheta_deg);
      so.delta.theta = dtheta_deg * kDeg;
      t.sonars.push_back(so);
    }
  }
  return t;
}

Result<robot::RobotModel> LoadRobotModel(const std::string& path) {
  auto root = LoadYamlFile(path);
  if (!root) return Result<robot::RobotModel>::Failure(root.error());
  YamlErrors errors(path);
  robot::RobotModel model;
  ReadModel(*root, &model, &errors);
  if (!errors.empty()) return Result<robot::RobotModel>::Failure(errors.ToString());
  return model;
}

}  // namespace sonarfleet::io
