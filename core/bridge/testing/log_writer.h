#pragma once
// Writes one LCM message into a log file as lcm-logger would (for replay tests).
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sonarfleet::testing_support {

template <typename Msg>
void WriteLogEvent(lcm::LogFile& log, const std::string& channel, int64_t utime, const Msg& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.eventnum = 0;
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  log.writeEvent(&ev);
}

}  // namespace sonarfleet::testing_support
