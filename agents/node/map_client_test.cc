#include "agents/node/map_client.h"

#include <gtest/gtest.h>

#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/map_request_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/map_conversions.h"
#include "core/bridge/process_support.h"
#include "core/common/testing/test_grids.h"

namespace sonarfleet::agents {
namespace {

namespace ch = bridge::channels;

security::Keyring Keys() {
  security::Keyring k;
  EXPECT_TRUE(k.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
  EXPECT_TRUE(k.Add({2, security::KeyRole::kOperator, security::RandomSecret()}));
  return k;
}

// Several chunks of 60 bytes.
fleet::MapPayload Room(int64_t version, uint32_t seed) {
  return fleet::EncodeMap(testing_support::BoxedRoom(seed), version, "room", 60);
}

void Drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

// One 50 ms step of the bus: the simulator's clock at t, then the server's Tick.
void ClockAndServe(lcm::LCM& lcm, bridge::MapPublisher& service, int64_t t) {
  sim_clock_t clock{};
  clock.utime = t;
  lcm.publish(ch::kSimClock, &clock);
  Drain(lcm);
  service.Tick(t);
  Drain(lcm);
}

struct Heard {
  std::vector<drive_command_t> drives;
  std::vector<map_request_t> requests;
  void OnDrive(const lcm::ReceiveBuffer*, const std::string&, const drive_command_t* d) { drives.push_back(*d); }
  void OnRequest(const lcm::ReceiveBuffer*, const std::string&, const map_request_t* r) { requests.push_back(*r); }
};

// Everything the server would send, already on the bus: the client must assemble it, ask
// only for what it misses, and answer the lockstep clock with a standstill meanwhile.
TEST(MapClient, FetchesTheServedMapAndAnswersTheClockWhileWaiting) {
  lcm::LCM lcm("memq://");
  const security::Keyring keys = Keys();
  MapClient client(lcm, "r0", keys);
  Heard heard;
  lcm.subscribe(ch::Drive("r0"), &Heard::OnDrive, &heard);
  lcm.subscribe(ch::kMapRequest, &Heard::OnRequest, &heard);
  const fleet::MapPayload v3 = Room(3, 1);
  ASSERT_GE(v3.chunks.size(), 3u);
  map_manifest_t m = bridge::ToLcm(v3.description, bridge::WallUtime());
  bridge::Sign(&m, *keys.Find(1), 1, bridge::WallUtime());
  lcm.publish(ch::kMapManifest, &m);
  sim_clock_t clock{};
  clock.utime = 5'000'000;
  clock.lockstep = true;
  lcm.publish(ch::kSimClock, &clock);
  map_chunk_t forged = bridge::ChunkToLcm(v3, 1, 0);
  forged.data[0] ^= 1;
  lcm.publish(ch::kMapChunk, &forged);
  for (int32_t i = 0; i < static_cast<int32_t>(v3.chunks.size()); ++i) {
    const map_chunk_t c = bridge::ChunkToLcm(v3, i, 0);
    lcm.publish(ch::kMapChunk, &c);
  }
  auto got = client.FetchFirst(5.0);
  ASSERT_TRUE(got) << got.error();
  EXPECT_EQ(got->payload.description.version, 3);
  EXPECT_EQ(got->grid.geometry(), v3.description.geometry);
  EXPECT_EQ(got->key_id, 1);
  EXPECT_EQ(client.version(), 3);
  EXPECT_EQ(client.receiver().rejected().Get("bad_chunk"), 1) << "the forged chunk";
  Drain(lcm);
  ASSERT_EQ(heard.drives.size(), 1u);
  EXPECT_EQ(heard.drives[0].utime, 5'000'000);
  EXPECT_EQ(heard.drives[0].v_mps, 0.0);
  EXPECT_EQ(heard.drives[0].omega_radps, 0.0);
  ASSERT_GE(heard.requests.size(), 1u);
  EXPECT_EQ(heard.requests[0].robot_id, "r0");
  EXPECT_EQ(heard.requests[0].map_version, 3);
}

TEST(MapClient, FailsWithTheReasonWhenNoGenuineMapComes) {
  lcm::LCM lcm("memq://");
  const security::Keyring keys = Keys();
  MapClient client(lcm, "r0", keys);
  map_manifest_t m = bridge::ToLcm(Room(1, 1).description, bridge::WallUtime());
  bridge::Sign(&m, *keys.Find(2), 1, bridge::WallUtime());  // an operator key: not the server
  lcm.publish(ch::kMapManifest, &m);
  auto got = client.FetchFirst(0.3);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().find("wrong_key_role"), std::string::npos) << got.error();
}

// A newer version from the server's MapService is taken; the old one is not taken again.
TEST(MapClient, TakesEveryNewerServedVersion) {
  lcm::LCM lcm("memq://");
  const security::Keyring keys = Keys();
  bridge::Signer signer(*keys.Find(1), 10);
  bridge::MapPublisher service(lcm, ch::kMapDownload, &signer);  // as the fleet server serves
  MapClient client(lcm, "r0", keys);
  int64_t t = 10'000'000;
  auto run = [&](double seconds) -> std::vector<bridge::ReceivedMap> {
    std::vector<bridge::ReceivedMap> maps;
    for (int k = 0; k < seconds * 20; ++k) {
      t += 50'000;
      ClockAndServe(lcm, service, t);
      if (auto m = client.Poll()) maps.push_back(std::move(*m));
    }
    return maps;
  };
  service.Serve(Room(1, 1));
  auto first = run(2.0);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].payload.description.version, 1);
  service.Serve(Room(2, 2));
  auto second = run(3.0);
  ASSERT_EQ(second.size(), 1u) << "taken once, the repeats of its manifest are not new";
  EXPECT_EQ(second[0].payload.description.version, 2);
  EXPECT_TRUE(security::DigestsEqual(second[0].payload.description.sha256.data(),
                                    Room(2, 2).description.sha256.data()));
  EXPECT_EQ(client.receiver().rejected().Total(), 0) << client.receiver().rejected().ToString();
  EXPECT_GE(client.receiver().events().Get("repeat"), 2);
}

TEST(MapClient, ChoosesTheDirectivesVersionElseTheNewest) {
  EXPECT_EQ(MapClient::ChooseVersion(0, 0, {}), 0);
  EXPECT_EQ(MapClient::ChooseVersion(0, 1, {1, 2}), 2) << "none named: the newest";
  EXPECT_EQ(MapClient::ChooseVersion(1, 1, {1, 2}), 1) << "named: that one, not the newest";
  EXPECT_EQ(MapClient::ChooseVersion(1, 2, {1, 2}), 1) << "named an older one that is kept";
  EXPECT_EQ(MapClient::ChooseVersion(3, 2, {1, 2}), 2) << "named one not here yet: keep the one in use";
}

// The fleet server serves versions 1, 2, 3 in turn while its directive names the version the
// robot must use (fleet_server_node.cc: the served one; here also an older one).
TEST(MapClient, UsesTheVersionTheDirectiveNamesFetchingItWhenMissing) {
  lcm::LCM lcm("memq://");
  const security::Keyring keys = Keys();
  bridge::Signer signer(*keys.Find(1), 10);
  bridge::MapPublisher service(lcm, ch::kMapDownload, &signer);
  MapClientOptions options;
  options.keep_versions = 1;  // so that an older named version must be fetched again
  MapClient client(lcm, "r0", keys, options);
  int64_t t = 10'000'000, in_use = 0;
  // Runs for `seconds` with the directive naming `directed`; returns the versions switched to.
  auto run = [&](double seconds, int64_t directed) {
    std::vector<int64_t> switched;
    for (int k = 0; k < seconds * 20; ++k) {
      t += 50'000;
      ClockAndServe(lcm, service, t);
      if (auto m = client.Select(directed, in_use)) {
        in_use = m->payload.description.version;
        switched.push_back(in_use);
      }
    }
    return switched;
  };
  service.Serve(Room(1, 1));
  EXPECT_EQ(run(2.0, 0), std::vector<int64_t>{1}) << "no directive yet: the newest";
  service.Serve(Room(2, 2));
  EXPECT_TRUE(run(3.0, 1).empty()) << "version 2 is announced, but the directive names 1";
  EXPECT_EQ(client.kept_versions(), std::vector<int64_t>{2}) << "fetched all the same";
  EXPECT_EQ(run(1.0, 2), std::vector<int64_t>{2}) << "named now: taken at once";
  EXPECT_TRUE(run(2.0, 3).empty()) << "version 3 is not served yet";
  service.Serve(Room(3, 3));
  EXPECT_EQ(run(3.0, 3), std::vector<int64_t>{3});
  // The server goes back to version 1 (not kept any more): fetched again and used.
  service.Serve(Room(1, 1));
  EXPECT_EQ(run(3.0, 1), std::vector<int64_t>{1}) << client.receiver().events().ToString();
  EXPECT_TRUE(run(2.0, 1).empty()) << "and kept, not fetched over and over";
  // The one manifest of version 1 heard before the directive's version was looked at.
  EXPECT_EQ(client.receiver().rejected().Get("old_version"), 1) << client.receiver().rejected().ToString();
  EXPECT_EQ(client.receiver().rejected().Total(), 1) << client.receiver().rejected().ToString();
}

}  // namespace
}  // namespace sonarfleet::agents
