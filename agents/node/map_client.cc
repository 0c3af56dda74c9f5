#include "agents/node/map_client.h"

#include <algorithm>
#include <chrono>
#include <sonarfleet/drive_command_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::agents {

namespace ch = bridge::channels;

namespace {

bridge::MapReceiverOptions ReceiverOptions(bridge::MapReceiverOptions o, const std::string& robot_id) {
  o.signer_role = security::KeyRole::kServer;
  o.requester_id = robot_id;
  o.require_next_version = false;  // a robot takes the newest version it hears
  return o;
}

}  // namespace

MapClient::MapClient(lcm::LCM& lcm, const std::string& robot_id, security::Keyring keys,
                     const MapClientOptions& options)
    : lcm_(lcm),
      robot_id_(robot_id),
      receiver_(lcm, ch::kMapDownload, std::move(keys), ReceiverOptions(options.receiver, robot_id)),
      options_(options) {
  clock_sub_ = lcm_.subscribe(ch::kSimClock, &MapClient::OnClock, this);
}

MapClient::~MapClient() { lcm_.unsubscribe(clock_sub_); }

void MapClient::OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  clock_.OnClock(rbuf, channel);
  if (!answer_ticks_ || !clock_.simulated()) return;
  const drive_command_t stand_still = bridge::ToLcm(kinematics::Twist{}, clock_.sim_utime, robot_id_);
  lcm_.publish(ch::Drive(robot_id_), &stand_still);
}

Result<bridge::ReceivedMap> MapClient::FetchFirst(double timeout_s, const std::atomic<bool>* stop) {
  using R = Result<bridge::ReceivedMap>;
  answer_ticks_ = true;
  receiver_.Tick(clock_.Now());  // a clock before the first manifest, to judge its freshness
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end && !(stop && stop->load())) {
    lcm_.handleTimeout(20);
    if (auto m = receiver_.Tick(clock_.Now())) {
      answer_ticks_ = false;
      Keep(*m);
      return std::move(*m);
    }
  }
  answer_ticks_ = false;
  if (stop && stop->load()) return R::Failure("stopped while fetching the map");
  std::string why = receiver_.receiving_version() > 0
                        ? "version " + std::to_string(receiver_.receiving_version()) + " still misses " +
                              std::to_string(receiver_.missing_chunks()) + " chunks"
                        : "no verified MAP_MANIFEST heard";
  if (!receiver_.last_error().empty()) why += "; last problem: " + receiver_.last_error();
  return R::Failure("no map from the fleet server within " + std::to_string(static_cast<int>(timeout_s)) + " s: " + why);
}

std::optional<bridge::ReceivedMap> MapClient::Poll() {
  auto m = receiver_.Tick(clock_.Now());
  if (m) {
    Keep(*m);
  }
  return m;
}

void MapClient::Keep(const bridge::ReceivedMap& m) {
  const int64_t v = m.payload.description.version;
  kept_[v] = m;
  received_order_.erase(std::remove(received_order_.begin(), received_order_.end(), v), received_order_.end());
  received_order_.push_back(v);
  while (static_cast<int>(received_order_.size()) > std::max(1, options_.keep_versions)) {
    kept_.erase(received_order_.front());  // the one received longest ago
    received_order_.erase(received_order_.begin());
  }
}

std::vector<int64_t> MapClient::kept_versions() const {
  std::vector<int64_t> v;
  for (const auto& [version, map] : kept_) v.push_back(version);
  return v;
}

int64_t MapClient::ChooseVersion(int64_t directed, int64_t in_use, const std::vector<int64_t>& kept) {
  if (directed > 0) return std::find(kept.begin(), kept.end(), directed) != kept.end() ? directed : in_use;
  return kept.empty() ? in_use : std::max(in_use, kept.back());  // none named: the newest
}

std::optional<bridge::ReceivedMap> MapClient::Select(int64_t directed, int64_t in_use) {
  Poll();
  const int64_t want = ChooseVersion(directed, in_use, kept_versions());
  if (directed > 0 && want != directed && directed < receiver_.have_version() && refetch_requested_ != directed) {
    // Named but older than what the receiver has (and no longer kept): let it take that
    // version again when the server announces it.
    receiver_.SetHave(directed - 1, security::Digest{});
    refetch_requested_ = directed;
  }
  if (want == in_use) return std::nullopt;
  return kept_.at(want);
}

}  // namespace sonarfleet::agents
