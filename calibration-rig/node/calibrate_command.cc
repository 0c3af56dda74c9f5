#include "calibration-rig/node/calibrate_command.h"

#include "calibration-rig/node/rig_model.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/flags.h"
#include "core/common/robot_id.h"
#include "core/io/calibration_io.h"
#include "core/io/trajectory_io.h"
#include "core/io/robot_model_io.h"
#include "sim/engine/world.h"

namespace sonarfleet::rig {

namespace {

namespace ch = bridge::channels;
constexpr double kDeg = M_PI / 180.0;

template <typename Msg, typename Out>
bool DecodeEvent(const lcm::LogEvent& ev, Counters* rejected, Out* out) {
  Msg msg;
  if (msg.decode(ev.data, 0, ev.datalen) < 0) {
    rejected->Increment("undecodable");
    return false;
  }
  auto converted = bridge::FromLcm(msg);
  if (!converted) {
    rejected->Increment("malformed");
    return false;
  }
  *out = *converted;
  return true;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof(b), "%.7g", v);
  return b;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string PoseJson(const geometry::Pose2& p) {
  return "{\"x_m\": " + Num(p.x) + ", \"y_m\": " + Num(p.y) + ", \"theta_deg\": " + Num(p.theta / kDeg) + "}";
}

// The JSON report: every estimate with its uncertainty and, when the truth is known
// (simulation), the truth and the error.
std::string Report(const std::string& robot_id, const robot::RobotModel& nominal, const robot::RobotModel* truth,
                   const calibration::RobotCalibrationResult& r, const CalibrationLog& log, size_t num_reference, size_t num_encoders,
                   double reference_rms_m, double cpu_s) {
  std::string j = "{\n  \"robot_id\": " + Quote(robot_id) + ",\n  \"model\": " + Quote(nominal.name) + ",\n";
  j += "  \"data\": {\"log_events\": " + std::to_string(log.events) + ", \"rejected\": " +
       std::to_string(log.rejected.Total()) + ", \"reference_poses\": " + std::to_string(num_reference) +
       ", \"encoder_samples\": " + std::to_string(num_encoders) + ", \"laser_scans\": " +
       std::to_string(r.num_scans) + ", \"scans_with_lines\": " + std::to_string(r.num_scans_with_lines) +
       ", \"walls\": " + std::to_string(r.num_walls) + ", \"sonar_readings\": " + std::to_string(r.num_sonar_readings) +
       ", \"sonar_observations\": " + std::to_string(r.num_observations) +
       ", \"reference_vs_ground_truth_rms_m\": " + Num(reference_rms_m) + "},\n";
  j += "  \"solve_cpu_s\": " + Num(cpu_s) + ",\n  \"kinematics\": ";
  if (r.kinematics) {
    const auto& k = *r.kinematics;
    auto param = [&](const char* name, double est, double std, double nominal_v, double truth_v) {
      std::string s = std::string("\"") + name + "\": {\"estimate\": " + Num(est) + ", \"std\": " + Num(std) +
                      ", \"nominal\": " + Num(nominal_v);
      if (truth) s += ", \"truth\": " + Num(truth_v) + ", \"error_pct\": " + Num(100.0 * (est / truth_v - 1.0));
      return s + "}";
    };
    j += "{" + param("wheel_radius_left_m", k.params.wheel_radius_left_m, k.std_wheel_radius_left_m,
                     nominal.kinematics.wheel_radius_left_m, truth ? truth->kinematics.wheel_radius_left_m : 0) +
         ",\n    " +
         param("wheel_radius_right_m", k.params.wheel_radius_right_m, k.std_wheel_radius_right_m,
               nominal.kinematics.wheel_radius_right_m, truth ? truth->kinematics.wheel_radius_right_m : 0) +
         ",\n    " +
         param("baseline_m", k.params.baseline_m, k.std_baseline_m, nominal.kinematics.baseline_m,
               truth ? truth->kinematics.baseline_m : 0) +
         ",\n    \"segments\": " + std::to_string(k.num_segments) + ", \"rejected_still\": " +
         std::to_string(k.num_rejected_still) + ", \"rejected_gap\": " + std::to_string(k.num_rejected_gap) +
         ", \"rejected_outlier\": " + std::to_string(k.num_rejected_outlier) + ", \"residual_rms_m\": " +
         Num(k.residual_rms_m) + ", \"residual_rms_deg\": " + Num(k.residual_rms_rad / kDeg) + "}";
  } else {
    j += "{\"error\": " + Quote(r.kinematics_error) + "}";
  }
  j += ",\n  \"sonars\": [";
  for (size_t i = 0; i < r.sonars.size(); ++i) {
    const auto& s = r.sonars[i];
    j += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(s.index) + ", \"guess\": " + PoseJson(s.guess);
    if (s.calibration) {
      const auto& c = *s.calibration;
      j += ", \"estimate\": " + PoseJson(c.pose) + ", \"std\": {\"x_m\": " + Num(c.std_x_m) + ", \"y_m\": " +
           Num(c.std_y_m) + ", \"theta_deg\": " + Num(c.std_theta_rad / kDeg) + "}, \"readings\": " +
           std::to_string(c.num_observations) + ", \"associated\": " + std::to_string(c.num_associated) +
           ", \"inliers\": " + std::to_string(c.num_inliers) + ", \"edge\": " + std::to_string(c.num_edge) +
           ", \"rms_error_m\": " + Num(c.rms_error_m) + ", \"iterations\": " + std::to_string(c.iterations);
      if (truth && i < truth->sonar.mounts.size()) {
        const geometry::Pose2& t = truth->sonar.mounts[i].pose;
        j += ", \"truth\": " + PoseJson(t) + ", \"error_m\": " + Num((c.pose.translation() - t.translation()).norm()) +
             ", \"error_deg\": " + Num(std::abs(geometry::NormalizeAngle(c.pose.theta - t.theta)) / kDeg);
      }
    } else {
      j += ", \"error\": " + Quote(s.error);
    }
    j += "}";
  }
  return j + "\n  ]\n}\n";
}

void Usage(std::FILE* out) {
  std::fprintf(out,
               "usage: calibration-rig calibrate --log IN.lcmlog --trajectory FILE [--robot ID] [--model NAME|PATH]\n"
               "         [--out CALIB.yaml] [--report FILE.json] [--world NAME|PATH]\n"
               "  Wheel radii + baseline from ODOM_<id> ticks against the trajectory (lines 'timestamp_s x y theta',\n"
               "  as `calibration-rig slam --trajectory` writes), then every sonar's pose from SONAR_<id> against\n"
               "  the lines of LASER_<id>, starting at the model's mounts. --world: the simulated world the log was\n"
               "  recorded in; the report then has the truth and the error of every estimate.\n");
}

}  // namespace

Result<CalibrationLog> ReadCalibrationLog(const std::string& path, const std::string& robot_id) {
  lcm::LogFile log(path, "r");
  if (!log.good()) return Result<CalibrationLog>::Failure(path + ": cannot open LCM log");
  CalibrationLog out;
  const std::string odom = ch::Odometry(robot_id), sonar = ch::Sonar(robot_id), laser = ch::Laser(robot_id),
                    truth = ch::GroundTruth(robot_id);
  int64_t last_odom = INT64_MIN;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++out.events;
    if ((out.events & 0x3fff) == 0) std::fprintf(stderr, "\rreading %s: %lld events", path.c_str(), (long long)out.events);
    if (ev->channel == odom) {
      sensors::OdometryMeasurement m;
      if (!DecodeEvent<odometry_t>(*ev, &out.rejected, &m)) continue;
      if (m.utime <= last_odom) {
        out.rejected.Increment("odometry_out_of_order");
        continue;
      }
      last_odom = m.utime;
      out.ticks_per_revolution = m.ticks_per_revolution;
      out.input.encoders.push_back({m.utime, m.left_ticks, m.right_ticks});
    } else if (ev->channel == sonar) {
      sensors::SonarScan s;
      if (DecodeEvent<sonar_scan_t>(*ev, &out.rejected, &s)) out.input.sonar.push_back(std::move(s));
    } else if (ev->channel == laser) {
      sensors::LaserScan s;
      if (DecodeEvent<laser_scan_t>(*ev, &out.rejected, &s)) out.input.scans.push_back(std::move(s));
    } else if (ev->channel == truth) {
      sensors::GroundTruth g;
      if (DecodeEvent<ground_truth_t>(*ev, &out.rejected, &g)) out.ground_truth.push_back(g);
    }
  }
  std::fprintf(stderr, "\rreading %s: %lld events\n", path.c_str(), (long long)out.events);
  auto by_time = [](const auto& a, const auto& b) { return a.utime < b.utime; };
  std::stable_sort(out.input.scans.begin(), out.input.scans.end(), by_time);
  std::stable_sort(out.input.sonar.begin(), out.input.sonar.end(), by_time);
  std::stable_sort(out.ground_truth.begin(), out.ground_truth.end(), by_time);
  return out;
}

int RunCalibrate(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Bool("help")) {
    Usage(stdout);
    return 0;
  }
  const std::string log_path = flags.String("log", "");
  const std::string trajectory_path = flags.String("trajectory", "");
  const std::string robot_id = flags.String("robot", "ref");
  const std::string model_name = flags.String("model", "reference");
  const std::string out_path = flags.String("out", "");
  const std::string report_path = flags.String("report", "");
  const std::string world_name = flags.String("world", "");
  std::string usage_error = flags.Errors();
  if (usage_error.empty() && log_path.empty()) usage_error = "--log is required";
  if (usage_error.empty() && trajectory_path.empty()) usage_error = "--trajectory is required";
  if (usage_error.empty() && !IsValidRobotId(robot_id)) usage_error = "--robot '" + robot_id + "' is not a valid robot id";
  if (!usage_error.empty()) {
    std::fprintf(stderr, "calibration-rig calibrate: %s\n", usage_error.c_str());
    Usage(stderr);
    return 2;
  }
  auto fail = [](const std::string& e) {
    std::fprintf(stderr, "calibration-rig calibrate: %s\n", e.c_str());
    return 1;
  };
  auto model = LoadRigModel(model_name);
  if (!model) return fail(model.error());
  auto reference = io::LoadTrajectory(trajectory_path);
  if (!reference) return fail(reference.error());
  auto log = ReadCalibrationLog(log_path, robot_id);
  if (!log) return fail(log.error());
  if (log->rejected.Total() > 0) std::fprintf(stderr, "rejected messages: %s\n", log->rejected.ToString().c_str());
  if (log->input.encoders.empty()) return fail(log_path + ": no " + ch::Odometry(robot_id) + " messages");
  if (log->input.scans.empty()) return fail(log_path + ": no " + ch::Laser(robot_id) + " messages");
  if (log->ticks_per_revolution != model->kinematics.ticks_per_revolution) {
    return fail("the log's odometry has " + std::to_string(log->ticks_per_revolution) +
                " ticks per revolution, model '" + model->name + "' " +
                std::to_string(model->kinematics.ticks_per_revolution));
  }
  std::optional<robot::RobotModel> truth;
  if (!world_name.empty()) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(world_name), {sim::DefaultRobotsDir()});
    if (!world) return fail(world.error());
    for (const auto& r : world->robots) {
      if (r.id == robot_id) truth = r.truth;
    }
    if (!truth) return fail("world '" + world_name + "' has no robot '" + robot_id + "'");
  }
  // How far the reference trajectory is from the ground truth (simulation only).
  double reference_rms_m = NAN;
  if (!log->ground_truth.empty()) {
    std::vector<geometry::StampedPose> gt;
    for (const auto& g : log->ground_truth) gt.push_back({g.utime, g.pose});
    double ss = 0.0;
    int n = 0;
    for (const auto& p : *reference) {
      const auto g = calibration::InterpolatePose(gt, p.utime, 100000);
      if (!g) continue;
      ss += (g->translation() - p.pose.translation()).squaredNorm();
      ++n;
    }
    if (n > 0) reference_rms_m = std::sqrt(ss / n);
  }

  calibration::CalibrationInput input = std::move(log->input);
  input.reference = std::move(*reference);
  std::fprintf(stderr, "calibrating robot %s (model %s): %zu reference poses, %zu encoder samples, %zu scans, %zu sonar scans\n",
               robot_id.c_str(), model->name.c_str(), input.reference.size(), input.encoders.size(), input.scans.size(),
               input.sonar.size());
  const std::clock_t c0 = std::clock();
  const calibration::RobotCalibrationResult r = calibration::CalibrateRobot(*model, {}, input, {});
  const double cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;

  // Summary.
  if (r.kinematics) {
    const auto& k = *r.kinematics;
    std::fprintf(stderr, "kinematics: wheel radius left %.5f m (+- %.5f), right %.5f m (+- %.5f), baseline %.4f m (+- %.4f); "
                 "%d segments, residual %.3f m / %.2f deg\n",
                 k.params.wheel_radius_left_m, k.std_wheel_radius_left_m, k.params.wheel_radius_right_m,
                 k.std_wheel_radius_right_m, k.params.baseline_m, k.std_baseline_m, k.num_segments, k.residual_rms_m,
                 k.residual_rms_rad / kDeg);
  } else {
    std::fprintf(stderr, "kinematics: NOT calibrated: %s\n", r.kinematics_error.c_str());
  }
  int failed = r.kinematics ? 0 : 1;
  for (const auto& s : r.sonars) {
    if (s.calibration) {
      const auto& c = *s.calibration;
      std::fprintf(stderr, "sonar %d: (%.4f, %.4f) m, %.2f deg  (+- %.4f, %.4f m, %.3f deg), %d readings\n", s.index,
                   c.pose.x, c.pose.y, c.pose.theta / kDeg, c.std_x_m, c.std_y_m, c.std_theta_rad / kDeg, c.num_inliers);
    } else {
      ++failed;
      std::fprintf(stderr, "sonar %d: NOT calibrated: %s\n", s.index, s.error.c_str());
    }
  }
  std::fprintf(stderr, "solve: %.2f s CPU; %s\n", cpu_s,
               failed == 0 ? "everything calibrated" : (std::to_string(failed) + " parameter group(s) failed").c_str());
  if (!out_path.empty()) {
    const io::RobotCalibrationRecord rec = calibration::ToRecord(
        r, robot_id, model->name, input.reference.back().utime,
        "calibration-rig calibrate --log " + log_path + " --trajectory " + trajectory_path);
    if (const Status st = io::SaveCalibration(out_path, rec); !st.ok()) return fail(st.error());
    std::fprintf(stderr, "wrote: %s\n", out_path.c_str());
  }
  if (!report_path.empty()) {
    std::FILE* f = std::fopen(report_path.c_str(), "w");
    if (f == nullptr) return fail(report_path + ": cannot write report");
    const std::string j =
        Report(robot_id, *model, truth ? &*truth : nullptr, r, *log, input.reference.size(), input.encoders.size(),
               reference_rms_m, cpu_s);
    std::fputs(j.c_str(), f);
    if (std::fclose(f) != 0) return fail(report_path + ": write failed");
    std::fprintf(stderr, "wrote: %s\n", report_path.c_str());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace sonarfleet::rig
