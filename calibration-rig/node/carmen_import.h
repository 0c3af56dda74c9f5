#pragma once
// carmen2lcm: a CARMEN log (core/io/carmen_log.h) as an LCM log file (lcm::LogFile, no
// network), so recorded real data replays through the system (issue 3 item 2).
//
// Per laser scan k, in this order and all at one utime t_k:
//   LASER_<id>         laser_scan_t, the scan (laser_pose: the log's laser offset, or the
//                      robot model's laser mount with model_laser_offset)
//   SONAR_<id>         sonar_scan_t, with a virtual sonar model only: core/sensors/virtual_sonar.h
//                      (sonars the laser does not cover are absent from the scan)
//   ODOM_<id>          odometry_t, the raw odometry at the scan (leak-free: resets removed)
//   GROUND_TRUTH_<id>  ground_truth_t, the pose logged on the laser line. For the corrected
//                      logs that is the SLAM-corrected reference, NOT true ground truth.
// Between scans, every other ODOM line of the log becomes an ODOM_<id> message, in file order.
// Sonar before odometry: fleet-agent --replay updates at odometry, so the scan's sonar
// reading is used with the motion up to the scan.
//
// odometry_t fields the log does not have: ticks are derived from the motion with the
// given kinematics (arc length and heading change split onto the wheels; lateral motion,
// which a differential drive cannot make, is lost in them; `pose` keeps it), v and omega
// are the pose differences over the synthesized times. ground_truth_t v/omega likewise.
//
// Times: events keep file order; utime_i (us) is synthesized from the raw timestamps r_i:
// t_i = max(r_i, t_{i-1} + 1 us) when r_i >= t_{i-1} and r_i - t_{i-1} <= max_time_gap_s,
// else t_{i-1} + time_step_s (Intel's timestamps go backwards at places). When fewer than
// half the events have distinct raw timestamps (CSAIL's carry 6 significant digits, i.e.
// 10^4 s steps), all times are t_i = r_0 + i * time_step_s.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/counters.h"
#include "core/common/result.h"
#include "core/io/carmen_log.h"
#include "core/kinematics/diff_drive.h"
#include "core/robot/robot_model.h"
#include "core/sensors/virtual_sonar.h"

namespace sonarfleet::rig {

struct CarmenImportOptions {
  std::string robot_id = "r0";
  double flaser_max_range_m = 80.0;  // FLASER lines do not say; SICK LMS logs read 81.83 for "no return"
  double laser_min_range_m = 0.01;   // shorter (CARMEN writes 0 for no reading): invalid rays
  double time_step_s = 0.1;          // synthesized time step
  double max_time_gap_s = 60.0;      // a larger forward jump of the raw time is not trusted
  kinematics::DiffDriveParams kinematics;  // for the encoder ticks
  std::optional<robot::RobotModel> virtual_sonar;  // writes SONAR_<id> when set
  bool model_laser_offset = false;  // laser_pose = virtual_sonar->laser->pose instead of the log's
  sensors::VirtualSonarOptions virtual_sonar_options;
};

struct CarmenImportStats {
  int64_t scans = 0;
  int64_t odometry = 0;         // ODOM_<id> messages
  int64_t sonar_scans = 0;
  Counters sonar_readings;      // by status: valid, no_echo, too_close, absent (not covered)
  int64_t times_synthesized = 0;  // events whose utime is not their raw timestamp
  bool coarse_timestamps = false;
  double duration_s = 0.0;
};

// Monotonic event times (us) from raw timestamps (s) in file order; rules above.
std::vector<int64_t> SynthesizeTimes(const std::vector<double>& raw_s, const CarmenImportOptions& options,
                                     bool* coarse = nullptr);

// Writes `log` to out_path. On failure (a message the bridge rejects, a write error) it
// returns why and leaves no file at out_path (it writes out_path + ".partial" and renames).
Result<CarmenImportStats> WriteCarmenAsLcm(const io::CarmenLog& log, const CarmenImportOptions& options,
                                           const std::string& out_path);

// LoadCarmenLog + WriteCarmenAsLcm.
Result<CarmenImportStats> ImportCarmenFile(const std::string& in_path, const CarmenImportOptions& options,
                                           const std::string& out_path);

}  // namespace sonarfleet::rig
