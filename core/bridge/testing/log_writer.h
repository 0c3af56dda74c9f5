#pragma once
// Writing LCM log files in tests, as lcm-logger would, without a network.
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sonarfleet::testing_support {

// Appends `msg` as one event on `channel` stamped `utime`.
template <typename Msg>
void WriteLogEvent(lcm::LogFile& log, const std::string& channel, int64_t utime, const Msg& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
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
