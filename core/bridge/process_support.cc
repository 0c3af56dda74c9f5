#include "core/bridge/process_support.h"

#include <lcm/lcm.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <random>
#include <regex>
#include <sonarfleet/heartbeat_t.hpp>
#include <unordered_map>

#include "core/bridge/channels.h"

namespace sonarfleet::bridge {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop.store(true); }
}  // namespace

std::atomic<bool>& InstallStopSignalHandlers() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  return g_stop;
}

int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

HeartbeatPublisher::HeartbeatPublisher(lcm::LCM& lcm, std::string process, std::string robot_id)
    : lcm_(lcm), process_(std::move(process)), robot_id_(std::move(robot_id)),
      start_(std::chrono::steady_clock::now()), last_(start_) {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) == 0) host_ = name;
}

void HeartbeatPublisher::MaybePublish(int64_t utime, double period_s) {
  const auto now = std::chrono::steady_clock::now();
  if (published_ && std::chrono::duration<double>(now - last_).count() < period_s) return;
  published_ = true;
  last_ = now;
  heartbeat_t hb;
  hb.utime = utime;
  hb.process = process_;
  hb.robot_id = robot_id_;
  hb.host = host_;
  hb.pid = static_cast<int32_t>(getpid());
  hb.seq = ++seq_;
  hb.uptime_s = std::chrono::duration<double>(now - start_).count();
  hb.version = SONARFLEET_VERSION;
  lcm_.publish(channels::kHeartbeat, &hb);
}

namespace {

struct DropState {
  std::mutex mu;
  bool configured = false;
  MessageDropOptions options;
  std::regex exempt;
  std::unordered_map<std::string, bool> exempt_by_channel;
  std::mt19937_64 rng;
  MessageDropCounts counts;
  bool report_registered = false;
};

// Never destroyed: LCM may deliver (and the exit report runs) after static destructors.
DropState& Drop() {
  static DropState* state = new DropState;
  return *state;
}

void ReportDropsAtExit() {
  const MessageDropCounts c = GetMessageDropCounts();
  std::fprintf(stderr,
               "sonarfleet-drop: %s (pid %d): dropped %lld of %lld received messages (%.1f %%), %lld exempt\n",
               program_invocation_short_name, static_cast<int>(getpid()), static_cast<long long>(c.dropped),
               static_cast<long long>(c.received), c.received > 0 ? 100.0 * c.dropped / c.received : 0.0,
               static_cast<long long>(c.exempt));
}

void ConfigureLocked(DropState& d, const MessageDropOptions& options) {
  d.options = options;
  d.exempt = std::regex(options.exempt_regex);
  d.exempt_by_channel.clear();
  d.rng.seed(options.seed);
  d.counts = {};
  d.configured = true;
  if (options.percent > 0 && !d.report_registered) {
    d.report_registered = true;
    std::atexit(ReportDropsAtExit);
  }
}

void EnsureConfiguredLocked(DropState& d) {
  if (d.configured) return;
  auto options = MessageDropOptionsFromEnvironment();
  if (!options) {
    std::fprintf(stderr, "%s: %s\n", program_invocation_short_name, options.error().c_str());
    std::_Exit(2);  // at start-up (the first subscription), under the lock: nothing to flush or run
  }
  ConfigureLocked(d, *options);
}

struct Subscriber {
  lcm_msg_handler_t handler;
  void* userdata;
};

// Called by LCM for every message of a wrapped subscription.
void FilterMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  const auto* s = static_cast<const Subscriber*>(user);
  bool drop = false;
  {
    DropState& d = Drop();
    std::lock_guard<std::mutex> lock(d.mu);
    auto it = d.exempt_by_channel.find(channel);
    if (it == d.exempt_by_channel.end())
      it = d.exempt_by_channel.emplace(channel, std::regex_match(channel, d.exempt)).first;
    if (it->second) {
      ++d.counts.exempt;
    } else {
      ++d.counts.received;
      drop = std::uniform_real_distribution<double>(0.0, 100.0)(d.rng) < d.options.percent;
      if (drop) ++d.counts.dropped;
    }
  }
  // Outside the lock: a handler may subscribe.
  if (!drop) s->handler(rbuf, channel, s->userdata);
}

}  // namespace

Result<MessageDropOptions> MessageDropOptionsFromEnvironment() {
  MessageDropOptions o;
  if (const char* p = std::getenv("SONARFLEET_DROP_PERCENT"); p != nullptr && *p != '\0') {
    char* end = nullptr;
    errno = 0;
    o.percent = std::strtod(p, &end);
    if (errno != 0 || *end != '\0' || !std::isfinite(o.percent) || o.percent < 0 || o.percent > 100)
      return Result<MessageDropOptions>::Failure(std::string("SONARFLEET_DROP_PERCENT='") + p +
                                                 "': want a number in [0, 100]");
  }
  if (const char* p = std::getenv("SONARFLEET_DROP_SEED"); p != nullptr && *p != '\0') {
    char* end = nullptr;
    errno = 0;
    o.seed = std::strtoull(p, &end, 10);
    if (errno != 0 || *end != '\0' || *p == '-')
      return Result<MessageDropOptions>::Failure(std::string("SONARFLEET_DROP_SEED='") + p +
                                                 "': want an unsigned integer");
  }
  return o;
}

void ConfigureMessageDrop(const MessageDropOptions& options) {
  DropState& d = Drop();
  std::lock_guard<std::mutex> lock(d.mu);
  ConfigureLocked(d, options);
}

MessageDropCounts GetMessageDropCounts() {
  DropState& d = Drop();
  std::lock_guard<std::mutex> lock(d.mu);
  return d.counts;
}

}  // namespace sonarfleet::bridge

// The link-time wrap of lcm_subscribe (core/CMakeLists.txt). With no drop configured a
// subscription is liblcm's own; otherwise its handler runs behind FilterMessage. The
// Subscriber is never freed: LCM may still call a handler that is being unsubscribed.
// Every subscription also gets a queue of kSubscriptionQueueCapacity messages: liblcm's
// default of 30 silently drops whatever arrives while a process is busy for a moment (a
// 300 ms stall lost 29 % of 200 robots' STATUS; an agent building its sonar tables, or
// a lockstep run on a loaded machine, lost sensor messages and with them determinism).
extern "C" lcm_subscription_t* __real_lcm_subscribe(lcm_t* lcm, const char* channel, lcm_msg_handler_t handler,
                                                   void* userdata);
namespace {
constexpr int kSubscriptionQueueCapacity = 10000;
lcm_subscription_t* WithQueue(lcm_subscription_t* subscription) {
  if (subscription) lcm_subscription_set_queue_capacity(subscription, kSubscriptionQueueCapacity);
  return subscription;
}
}  // namespace

extern "C" lcm_subscription_t* __wrap_lcm_subscribe(lcm_t* lcm, const char* channel, lcm_msg_handler_t handler,
                                                   void* userdata) {
  using namespace sonarfleet::bridge;
  {
    DropState& d = Drop();
    std::lock_guard<std::mutex> lock(d.mu);
    EnsureConfiguredLocked(d);
    if (!(d.options.percent > 0)) return WithQueue(__real_lcm_subscribe(lcm, channel, handler, userdata));
  }
  return WithQueue(__real_lcm_subscribe(lcm, channel, &FilterMessage, new Subscriber{handler, userdata}));
}
