#include "core/fleet/robot_health.h"

namespace sonarfleet::fleet {

const char* HealthName(Health h) {
  switch (h) {
    case Health::kOk: return "ok";
    case Health::kNotLocalized: return "not_localized";
    case Health::kLost: return "lost";
    case Health::kStuck: return "stuck";
    case Health::kSilent: return "silent";
  }
  return "?";
}

void HealthTracker::OnReport(const std::string& robot_id, const RobotReport& r) {
  Entry& e = robots_[robot_id];
  // An old packet arriving late is ignored. A big jump back is the robot's clock changing
  // source (an agent runs on the wall clock until the simulator's SIM_CLOCK arrives, or it
  // restarted): from then on its reports are the current ones.
  const int64_t late_us = e.last.utime - r.utime;
  if (late_us > 0 && late_us * 1e-6 <= options_.clock_jump_back_s) return;
  e.last = r;
  e.lost_since = r.lost ? (e.lost_since < 0 ? r.utime : e.lost_since) : -1;
  e.stuck_since = r.stuck ? (e.stuck_since < 0 ? r.utime : e.stuck_since) : -1;
}

std::vector<HealthChange> HealthTracker::Evaluate(int64_t now) {
  std::vector<HealthChange> changes;
  for (auto& [id, e] : robots_) {
    Health h = Health::kOk;
    if ((now - e.last.utime) * 1e-6 > options_.silent_after_s) {
      h = Health::kSilent;
    } else if (e.lost_since >= 0 && (now - e.lost_since) * 1e-6 >= options_.lost_after_s) {
      h = Health::kLost;
    } else if (e.stuck_since >= 0 && (now - e.stuck_since) * 1e-6 >= options_.stuck_after_s) {
      h = Health::kStuck;
    } else if (!e.last.localized) {
      h = Health::kNotLocalized;
    }
    if (h != e.health) changes.push_back({id, e.health, h, now});
    e.health = h;
  }
  return changes;
}

Health HealthTracker::HealthOf(const std::string& id) const {
  auto it = robots_.find(id);
  return it == robots_.end() ? Health::kSilent : it->second.health;
}

int64_t HealthTracker::LastSeen(const std::string& id) const {
  auto it = robots_.find(id);
  return it == robots_.end() ? -1 : it->second.last.utime;
}

std::vector<std::string> HealthTracker::Robots() const {
  std::vector<std::string> ids;
  for (const auto& [id, e] : robots_) ids.push_back(id);
  return ids;
}

}  // namespace sonarfleet::fleet
