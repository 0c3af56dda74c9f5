#include "fleet-server/node/map_service.h"

#include <gtest/gtest.h>

#include <sonarfleet/map_chunk_t.hpp>
#include <sonarfleet/map_manifest_t.hpp>
#include <sonarfleet/map_request_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/map_conversions.h"
#include "core/io/map_io.h"

namespace sonarfleet::server {
namespace {

namespace ch = bridge::channels;

// A robot's side: verify the manifest, ask for what is missing, assemble.
struct Client {
  security::Keyring keys;
  std::optional<fleet::MapAssembler> assembler;
  int bad_manifests = 0, bad_chunks = 0;
  void OnManifest(const lcm::ReceiveBuffer*, const std::string&, const map_manifest_t* m) {
    if (bridge::CheckSignature(*m, keys, security::KeyRole::kServer) != security::AuthVerdict::kOk) {
      ++bad_manifests;
      return;
    }
    auto d = bridge::FromLcm(*m);
    if (!d) return;
    if (!assembler || assembler->description().version != d->version) {
      auto a = fleet::MapAssembler::Start(*d);
      if (a) assembler.emplace(std::move(*a));
    }
  }
  void OnChunk(const lcm::ReceiveBuffer*, const std::string&, const map_chunk_t* c) {
    if (assembler && c->map_version == assembler->description().version && !assembler->Add(c->chunk_index, c->data))
      ++bad_chunks;
  }
};

TEST(MapService, ALateRobotGetsTheWholeMapVerifiedAndForgeriesAreDropped) {
  auto map = io::LoadRosMap(std::string(SONARFLEET_SOURCE_DIR) + "/maps/office.yaml");
  ASSERT_TRUE(map.ok()) << map.error();
  lcm::LCM lcm("memq://");
  security::Keyring keys;
  ASSERT_TRUE(keys.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
  bridge::Signer signer(*keys.Find(1), 100);
  MapService service(lcm, &signer, {/*manifest_period_s=*/1.0, /*max_chunks_per_second=*/100, /*chunk_bytes=*/1000});
  service.SetMap(map->grid, 7, "office");
  Client robot{keys, {}, 0, 0};
  lcm.subscribe(ch::kMapManifest, &Client::OnManifest, &robot);
  lcm.subscribe(ch::kMapChunk, &Client::OnChunk, &robot);
  auto drain = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  int64_t t = 1'000'000;
  service.Tick(t);
  drain();
  ASSERT_TRUE(robot.assembler.has_value()) << "the manifest was heard and verified";
  const auto missing = robot.assembler->Missing();
  ASSERT_GE(missing.size(), 2u) << "the office map takes several chunks";
  // A forged chunk before the real ones: dropped on arrival.
  map_chunk_t forged{};
  forged.map_version = 7;
  forged.chunk_index = 0;
  forged.num_chunks = static_cast<int32_t>(missing.size());
  forged.data.assign(1000, 0);
  forged.num_bytes = 1000;
  lcm.publish(ch::kMapChunk, &forged);
  map_request_t req{};
  req.robot_id = "r0";
  req.map_version = -1;
  req.num_chunk_indices = 0;  // everything
  lcm.publish(ch::kMapRequest, &req);
  drain();
  for (int k = 0; k < 20 && !robot.assembler->complete(); ++k) {
    t += 100'000;
    service.Tick(t);
    drain();
  }
  EXPECT_EQ(robot.bad_chunks, 1);
  ASSERT_TRUE(robot.assembler->complete());
  auto got = robot.assembler->Finish();
  ASSERT_TRUE(got) << got.error();
  EXPECT_EQ(got->geometry(), map->grid.geometry());
  EXPECT_LE(service.chunks_sent(), static_cast<int64_t>(missing.size())) << "each chunk sent once";
  // Bad requests are counted.
  req.map_version = 99;
  lcm.publish(ch::kMapRequest, &req);
  const uint8_t junk[3] = {1, 2, 3};
  lcm.publish(ch::kMapRequest, junk, 3);
  drain();
  EXPECT_EQ(service.rejected().Get("unknown_map_version"), 1);
  EXPECT_EQ(service.rejected().Get("malformed"), 1);
}

}  // namespace
}  // namespace sonarfleet::server
