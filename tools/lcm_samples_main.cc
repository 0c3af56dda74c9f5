// lcm-samples [--robot ID] [--count N] [--period-s S]
// Publishes a default-constructed message of the right type on every channel of the channel
// table (lcmtypes/README.md), for robot ID (default r0), N times (default 5) every S seconds
// (default 0.2): a test pattern for lcm-spy and fleet-logstat. Uses LCM_DEFAULT_URL; run it
// inside scripts/isolated unless you mean to send on the real network.
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <thread>

#include "core/bridge/channels.h"
#include "core/common/flags.h"
#include "tools/logstat/channel_types.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Has("help") || !flags.positional().empty()) {
    std::fprintf(stderr, "usage: lcm-samples [--robot ID] [--count N] [--period-s S]\n");
    return flags.Has("help") ? 0 : 2;
  }
  const std::string robot = flags.String("robot", "r0");
  const long long count = flags.Int("count", 5);
  const double period_s = flags.Double("period-s", 0.2);
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "lcm-samples: %s\n", e.c_str());
    return 2;
  }
  if (!bridge::channels::IsValidRobotId(robot) || count < 1 || !(period_s >= 0 && period_s < 3600)) {
    std::fprintf(stderr, "lcm-samples: need a valid --robot id, --count >= 1 and 0 <= --period-s < 3600\n");
    return 2;
  }
  lcm::LCM lcm;
  if (!lcm.good()) {
    std::fprintf(stderr, "lcm-samples: cannot open LCM (LCM_DEFAULT_URL)\n");
    return 1;
  }
  const auto channels = tools::TableChannels(robot);
  for (long long i = 0; i < count; ++i) {
    for (const auto& c : channels) {
      const auto buf = tools::EncodeDefault(*tools::ChannelType(c));
      lcm.publish(c, buf.data(), static_cast<unsigned>(buf.size()));
    }
    if (i + 1 < count) std::this_thread::sleep_for(std::chrono::duration<double>(period_s));
  }
  std::fprintf(stderr, "lcm-samples: %zu channels x %lld messages\n", channels.size(), count);
  return 0;
}
