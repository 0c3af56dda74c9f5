// sim-probe: an LCM client for the multi-process tests. It listens to every robot's
// odometry, sonar and ground truth, optionally drives one robot, and checks what it saw.
//   sim-probe --robots r0,r1 [--drive r0] [--timeout S] [--min-move M]
//   sim-probe --robots r0,r1 --observe   (print the last ground truth pose per robot)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <set>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/channels.h"
#include "core/common/flags.h"
#include "core/common/split.h"

using namespace sonarfleet;
namespace ch = bridge::channels;
using Clock = std::chrono::steady_clock;

namespace {

struct Seen {
  int odometry = 0, sonar = 0, truth = 0;
  bool have_first = false;
  pose2d_t first{}, last{};
};

class Probe {
 public:
  explicit Probe(lcm::LCM& lcm) : lcm_(lcm) {
    lcm_.subscribe(ch::RobotRegex(ch::kind::kOdometry), &Probe::OnAny, this);
    lcm_.subscribe(ch::RobotRegex(ch::kind::kSonar), &Probe::OnAny, this);
    lcm_.subscribe(ch::RobotRegex(ch::kind::kGroundTruth), &Probe::OnAny, this);
    lcm_.subscribe(ch::kSimClock, &Probe::OnClock, this);
  }
  std::map<std::string, Seen> seen;
  int64_t clock_utime = -1;
  Clock::time_point last_message = Clock::now();

 private:
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    sim_clock_t c;
    if (c.decode(rbuf->data, 0, rbuf->data_size) >= 0) clock_utime = c.utime;
    last_message = Clock::now();
  }
  void OnAny(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    last_message = Clock::now();
    if (auto id = ch::RobotIdFromChannel(ch::kind::kOdometry, channel)) {
      odometry_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) >= 0 && m.robot_id == *id) ++seen[*id].odometry;
    } else if (auto id2 = ch::RobotIdFromChannel(ch::kind::kSonar, channel)) {
      sonar_scan_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) >= 0 && m.robot_id == *id2 && m.num_readings > 0) ++seen[*id2].sonar;
    } else if (auto id3 = ch::RobotIdFromChannel(ch::kind::kGroundTruth, channel)) {
      ground_truth_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) < 0 || m.robot_id != *id3) return;
      Seen& s = seen[*id3];
      ++s.truth;
      if (!s.have_first) s.first = m.pose;
      s.have_first = true;
      s.last = m.pose;
    }
  }
  lcm::LCM& lcm_;
};

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"observe"});
  const auto robots = Split(flags.String("robots", ""));
  const std::string drive = flags.String("drive", "");
  const double timeout_s = flags.Double("timeout", 20.0);
  const double min_move_m = flags.Double("min-move", 0.3);
  const double drive_s = flags.Double("drive-seconds", 3.0);
  const bool observe = flags.Bool("observe");
  if (const std::string e = flags.Errors(); !e.empty() || robots.empty()) {
    std::fprintf(stderr, "sim-probe: %s\n", e.empty() ? "--robots is required" : e.c_str());
    return 2;
  }
  lcm::LCM lcm;
  if (!lcm.good()) {
    std::fprintf(stderr, "sim-probe: cannot open LCM\n");
    return 1;
  }
  Probe probe(lcm);
  const auto start = Clock::now();
  Clock::time_point drive_start{};
  bool driving = false, drove = false;
  auto next_cmd = start;
  while (std::chrono::duration<double>(Clock::now() - start).count() < timeout_s) {
    lcm.handleTimeout(10);
    if (observe) {
      // The simulation is over once its messages stop for a second.
      if (probe.clock_utime >= 0 && std::chrono::duration<double>(Clock::now() - probe.last_message).count() > 1.0)
        break;
      continue;
    }
    bool all_seen = true;
    for (const auto& r : robots) {
      const Seen& s = probe.seen[r];
      all_seen = all_seen && s.odometry > 0 && s.sonar > 0 && s.truth > 0;
    }
    if (!drive.empty() && all_seen && !driving && !drove) {
      driving = true;
      drive_start = Clock::now();
      probe.seen[drive].first = probe.seen[drive].last;
    }
    if (driving && Clock::now() >= next_cmd) {
      drive_command_t cmd;
      cmd.utime = probe.clock_utime;
      cmd.robot_id = drive;
      cmd.v_mps = 0.3;
      cmd.omega_radps = 0.0;
      lcm.publish(ch::Drive(drive), &cmd);
      next_cmd = Clock::now() + std::chrono::milliseconds(50);
      if (std::chrono::duration<double>(Clock::now() - drive_start).count() > drive_s) {
        driving = false;
        drove = true;
      }
    }
    if (all_seen && (drive.empty() || drove)) break;
  }
  int failures = 0;
  for (const auto& r : robots) {
    const Seen& s = probe.seen[r];
    const double moved = std::hypot(s.last.x_m - s.first.x_m, s.last.y_m - s.first.y_m);
    if (observe) {
      std::printf("%s %.6f %.6f %.6f\n", r.c_str(), s.last.x_m, s.last.y_m, s.last.theta_rad);
      continue;
    }
    std::printf("%s: odometry %d, sonar %d, ground truth %d messages, moved %.3f m\n", r.c_str(), s.odometry,
                s.sonar, s.truth, moved);
    if (s.odometry == 0 || s.sonar == 0 || s.truth == 0) {
      std::printf("FAIL: no data from %s\n", r.c_str());
      ++failures;
    }
    if (!drive.empty() && r == drive && moved < min_move_m) {
      std::printf("FAIL: %s moved %.3f m < %.3f m under a drive command\n", r.c_str(), moved, min_move_m);
      ++failures;
    }
    if (!drive.empty() && r != drive && moved > 0.01) {
      std::printf("FAIL: %s moved %.3f m without commands\n", r.c_str(), moved);
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}
