#pragma once
// The fleet server's view of each robot's health, from its status reports: a robot that
// stops reporting, reports lost localization for too long, or is stuck is marked, so its
// task can be re-dispatched and the teacher told. Pure: times come in as arguments.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sonarfleet::fleet {

enum class Health { kOk, kNotLocalized, kLost, kStuck, kSilent };
const char* HealthName(Health health);

struct RobotReport {
  int64_t utime = 0;
  bool localized = false;
  bool lost = false;   // the agent says its estimate is unusable
  bool stuck = false;  // the agent says it cannot make progress
};

struct HealthOptions {
  double silent_after_s = 2.0;  // no status for this long: silent (status comes at 10 Hz)
  double lost_after_s = 10.0;   // lost for this long: lost (not a passing glitch)
  double stuck_after_s = 5.0;
  // A report older than the last by more than this is the robot's clock changing source
  // (wall clock -> SIM_CLOCK, a restart), not a late packet: it is taken as current.
  double clock_jump_back_s = 60.0;
};

struct HealthChange {
  std::string robot_id;
  Health from, to;
  int64_t utime;
};

class HealthTracker {
 public:
  explicit HealthTracker(const HealthOptions& options = {}) : options_(options) {}
  void OnReport(const std::string& robot_id, const RobotReport& report);
  // Re-evaluates every robot at `now_utime`; returns what changed since the last call.
  std::vector<HealthChange> Evaluate(int64_t now_utime);
  Health HealthOf(const std::string& robot_id) const;
  int64_t LastSeen(const std::string& robot_id) const;  // -1 = never
  std::vector<std::string> Robots() const;

 private:
  struct Entry {
    RobotReport last;
    int64_t lost_since = -1, stuck_since = -1;
    Health health = Health::kNotLocalized;
  };
  HealthOptions options_;
  std::map<std::string, Entry> robots_;
};

}  // namespace sonarfleet::fleet
