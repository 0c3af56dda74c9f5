#include "calibration-rig/node/calibration_sim.h"

#include <algorithm>
#include <lcm/lcm-cpp.hpp>
#include <vector>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::rig {

Status WriteRigLog(const std::string& path, const std::string& id, const RigRecording& r) {
  namespace ch = bridge::channels;
  struct Event {
    int64_t utime;
    std::string channel;
    std::vector<uint8_t> data;
  };
  std::vector<Event> events;
  auto add = [&](int64_t utime, const std::string& channel, const auto& msg) {
    std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    events.push_back({utime, channel, std::move(buf)});
  };
  for (const auto& m : *r.odometry) add(m.utime, ch::Odometry(id), bridge::ToLcm(m, id));
  for (const auto& s : *r.sonar) add(s.utime, ch::Sonar(id), bridge::ToLcm(s, id));
  for (const auto& s : *r.laser) add(s.utime, ch::Laser(id), bridge::ToLcm(s, id));
  for (const auto& g : *r.ground_truth) add(g.utime, ch::GroundTruth(id), bridge::ToLcm(g, id));
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.utime < b.utime; });
  lcm::LogFile log(path, "w");
  if (!log.good()) return Status::Failure(path + ": cannot write LCM log");
  int64_t n = 0;
  for (Event& e : events) {
    lcm::LogEvent ev;
    ev.eventnum = n++;
    ev.timestamp = e.utime;
    ev.channel = e.channel;
    ev.datalen = static_cast<int32_t>(e.data.size());
    ev.data = e.data.data();
    if (log.writeEvent(&ev) != 0) return Status::Failure(path + ": write failed");
  }
  return OkStatus();
}

Status WriteCalibrationLog(const std::string& path, const sim::CalibrationSim& run) {
  return WriteRigLog(path, run.robot.id, {&run.odometry, &run.input.sonar, &run.input.scans, &run.ground_truth});
}

}  // namespace sonarfleet::rig
