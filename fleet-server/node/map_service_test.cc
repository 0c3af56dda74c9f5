#include "fleet-server/node/map_service.h"

#include <gtest/gtest.h>


#include <sonarfleet/map_chunk_t.hpp>
#include <sonarfleet/map_manifest_t.hpp>
#include <sonarfleet/map_request_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/map_conversions.h"
#include "core/bridge/calibration_conversions.h"
#include "core/common/testing/sample_calibration.h"
#include "core/common/testing/scratch_dir.h"
#include "core/common/testing/test_grids.h"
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
  MapServiceOptions options;
  options.max_chunks_per_second = 100;
  options.chunk_bytes = 1000;
  MapService service(lcm, &signer, options);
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

// A server's MapService with a store, a rig that uploads, and a listener of MAP_MANIFEST.
class UploadTest : public ::testing::Test {
 protected:
  UploadTest() : dir_("map_service") { lcm_.subscribe(ch::kMapManifest, &UploadTest::OnManifest, this); }
  static security::Keyring Keys() {
    security::Keyring k;
    EXPECT_TRUE(k.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
    EXPECT_TRUE(k.Add({2, security::KeyRole::kRig, security::RandomSecret()}));
    EXPECT_TRUE(k.Add({3, security::KeyRole::kOperator, security::RandomSecret()}));
    return k;
  }
  void OnManifest(const lcm::ReceiveBuffer*, const std::string&, const map_manifest_t* m) { served_ = *m; }
  std::unique_ptr<io::MapStore> OpenStore() {
    auto s = io::MapStore::Open(dir_.Path("fleet.db"));
    EXPECT_TRUE(s) << s.error();
    return s ? std::move(*s) : nullptr;
  }
  std::unique_ptr<MapService> Server(io::MapStore* store) {
    MapServiceOptions o;
    o.chunk_bytes = 700;
    o.upload_keys = keys_;
    o.store = store;
    auto server = std::make_unique<MapService>(lcm_, &server_signer_, o);
    server->Tick(t_);  // its clock, to judge the freshness of what comes
    return server;
  }
  void Drain() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  // Runs server (and rig) for `seconds` of 50 ms ticks.
  void Run(MapService& server, bridge::MapPublisher* rig, double seconds) {
    for (int k = 0; k < seconds * 20; ++k) {
      t_ += 50'000;
      if (rig) rig->Tick(t_);
      Drain();
      server.Tick(t_);
      Drain();
    }
  }
  static fleet::MapPayload Room(int64_t version, int wall_cells) {
    return fleet::EncodeMap(testing_support::BoxedRoom(wall_cells, wall_cells), version, "room", 100);
  }

  testing_support::ScratchDir dir_;
  security::Keyring keys_ = Keys();  // before the signers, which take its keys
  lcm::LCM lcm_{"memq://"};
  bridge::Signer server_signer_{*keys_.Find(1), 1000};
  bridge::Signer rig_signer_{*keys_.Find(2), 5000};
  std::optional<map_manifest_t> served_;
  int64_t t_ = 1'000'000'000;
};

TEST_F(UploadTest, AnUploadBecomesTheNextVersionStoredAndServedAsUploaded) {
  auto store = OpenStore();
  auto server = Server(store.get());
  ASSERT_TRUE(server->SetMap(testing_support::WalledRoom(80, 60, 2), 1, "initial"));
  bridge::MapPublisher rig(lcm_, ch::kMapUpload, &rig_signer_);
  const fleet::MapPayload v2 = Room(2, 5);
  ASSERT_GT(v2.chunks.size(), 1u);
  rig.Serve(v2);
  Run(*server, &rig, 3.0);
  EXPECT_EQ(server->version(), 2);
  EXPECT_EQ(server->events().Get("uploads_accepted"), 1);
  EXPECT_EQ(server->rejected().Total(), 0) << server->rejected().ToString();
  ASSERT_TRUE(served_);
  EXPECT_EQ(served_->map_version, 2);
  EXPECT_TRUE(security::DigestsEqual(served_->sha256, v2.description.sha256.data())) << "served byte for byte";
  EXPECT_EQ(bridge::CheckSignature(*served_, keys_, security::KeyRole::kServer), security::AuthVerdict::kOk);
  EXPECT_EQ(server->grid()->State(3, 3), grid::CellState::kOccupied);  // inside the 5-cell wall of v2
  auto list = store->List();
  ASSERT_TRUE(list);
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[1].source, "upload signed by key 2");
  // The rig keeps repeating until it sees MAP_MANIFEST: repeats change nothing.
  Run(*server, &rig, 2.0);
  EXPECT_EQ(server->version(), 2);
  EXPECT_EQ(server->rejected().Total(), 0) << server->rejected().ToString();
}

TEST_F(UploadTest, ARestartedServerServesTheNewestStoredVersion) {
  const fleet::MapPayload v2 = Room(2, 5);
  {
    auto store = OpenStore();
    auto server = Server(store.get());
    ASSERT_TRUE(server->SetMap(testing_support::WalledRoom(80, 60, 2), 1, "initial"));
    bridge::MapPublisher rig(lcm_, ch::kMapUpload, &rig_signer_);
    rig.Serve(v2);
    Run(*server, &rig, 3.0);
    ASSERT_EQ(server->version(), 2);
  }
  auto store = OpenStore();
  auto server = Server(store.get());
  EXPECT_EQ(server->version(), 2);
  EXPECT_FALSE(server->SetMap(testing_support::WalledRoom(80, 60, 2), 1, "--map again")) << "the stored map wins";
  served_.reset();
  Run(*server, nullptr, 1.1);
  ASSERT_TRUE(served_);
  EXPECT_EQ(served_->map_version, 2);
  EXPECT_TRUE(security::DigestsEqual(served_->sha256, v2.description.sha256.data()));
  EXPECT_EQ(server->rejected().Total(), 0) << server->rejected().ToString();
}

// Each bad upload is refused with its reason, and version 1 keeps being served.
TEST_F(UploadTest, BadUploadsAreRejectedWithAReasonAndTheMapStays) {
  auto store = OpenStore();
  auto server = Server(store.get());
  ASSERT_TRUE(server->SetMap(testing_support::WalledRoom(80, 60, 2), 1, "initial"));
  const fleet::MapPayload v2 = Room(2, 5);
  auto publish_manifest = [&](map_manifest_t m) {
    lcm_.publish(ch::kMapUploadManifest, &m);
    Run(*server, nullptr, 0.2);
  };
  auto expect_reason = [&](const std::string& reason) {
    EXPECT_EQ(server->rejected().Get("upload_" + reason), 1) << server->rejected().ToString();
    EXPECT_EQ(server->version(), 1);
  };
  map_manifest_t m = bridge::ToLcm(v2.description, t_);
  publish_manifest(m);  // unsigned
  expect_reason("bad_signature");
  map_manifest_t by_operator = m;
  bridge::Sign(&by_operator, *keys_.Find(3), 10, t_);
  publish_manifest(by_operator);
  expect_reason("wrong_key_role");
  map_manifest_t forged = m;
  bridge::Sign(&forged, *keys_.Find(2), 11, t_);
  forged.width += 1;  // changed after signing
  publish_manifest(forged);
  EXPECT_EQ(server->rejected().Get("upload_bad_signature"), 2);
  map_manifest_t old = m;
  bridge::Sign(&old, *keys_.Find(2), 12, t_ - 120'000'000);  // signed two minutes ago
  publish_manifest(old);
  expect_reason("stale");
  map_manifest_t skip = bridge::ToLcm(Room(5, 5).description, t_);
  bridge::Sign(&skip, *keys_.Find(2), 13, t_);
  publish_manifest(skip);
  expect_reason("wrong_version");
  map_manifest_t wrong_size = m;
  wrong_size.raw_bytes += 1;
  bridge::Sign(&wrong_size, *keys_.Find(2), 14, t_);
  publish_manifest(wrong_size);
  expect_reason("bad_size");
  map_manifest_t huge = m;
  huge.width = 20000;
  huge.height = 20000;
  huge.raw_bytes = int64_t{20000} * 20000;
  bridge::Sign(&huge, *keys_.Find(2), 15, t_);
  publish_manifest(huge);
  expect_reason("too_large");
  // Replayed: the same signed bytes again.
  map_manifest_t good = m;
  bridge::Sign(&good, *keys_.Find(2), 16, t_);
  lcm_.publish(ch::kMapUploadManifest, &good);
  lcm_.publish(ch::kMapUploadManifest, &good);
  Run(*server, nullptr, 0.2);
  expect_reason("replayed");
  // That genuine manifest started a transfer; corrupt chunks (not the signed hashes) are dropped.
  for (int32_t i = 0; i < static_cast<int32_t>(v2.chunks.size()); ++i) {
    map_chunk_t c = bridge::ChunkToLcm(v2, i, t_);
    c.data[c.data.size() / 2] ^= 0x10;
    lcm_.publish(ch::kMapUploadChunk, &c);
  }
  Run(*server, nullptr, 0.2);
  EXPECT_EQ(server->rejected().Get("upload_bad_chunk"), static_cast<int64_t>(v2.chunks.size()));
  // Nobody answers the requests: the transfer times out.
  Run(*server, nullptr, 31.0);
  expect_reason("timeout");
  EXPECT_GE(server->events().Get("uploads_accepted"), 0);
  auto list = store->List();
  ASSERT_TRUE(list);
  EXPECT_EQ(list->size(), 1u) << "nothing bad was stored";
}

// Chunks that match their signed hashes but do not make up the signed whole (or do not
// inflate to the cells the manifest says): refused as corrupt, and not fetched again.
TEST_F(UploadTest, APayloadThatDoesNotDecodeIsRejectedAsCorrupt) {
  auto store = OpenStore();
  auto server = Server(store.get());
  ASSERT_TRUE(server->SetMap(testing_support::WalledRoom(80, 60, 2), 1, "initial"));
  fleet::MapPayload v2 = Room(2, 5);
  v2.chunks[0][3] ^= 0xff;
  v2.description.chunk_sha256[0] = security::Sha256(v2.chunks[0].data(), v2.chunks[0].size());
  bridge::MapPublisher rig(lcm_, ch::kMapUpload, &rig_signer_);
  rig.Serve(v2);
  Run(*server, &rig, 3.0);
  EXPECT_EQ(server->version(), 1);
  EXPECT_EQ(server->rejected().Get("upload_corrupt"), 3) << "once per repeated manifest, fetched once";
  EXPECT_LE(rig.chunks_sent(), static_cast<int64_t>(v2.chunks.size()));
  // A correct upload afterwards goes through.
  rig.Serve(Room(2, 4));
  Run(*server, &rig, 2.0);
  EXPECT_EQ(server->version(), 2);
}

TEST(CalibrationService, StoresRigCalibrationsAndServesThemSignedAfterARestart) {
  testing_support::ScratchDir dir("calibration_service");
  lcm::LCM lcm("memq://");
  security::Keyring keys;
  ASSERT_TRUE(keys.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
  ASSERT_TRUE(keys.Add({2, security::KeyRole::kRig, security::RandomSecret()}));
  bridge::Signer server_signer(*keys.Find(1), 100);
  struct Heard {
    std::vector<calibration_t> got;
    void On(const lcm::ReceiveBuffer*, const std::string&, const calibration_t* c) { got.push_back(*c); }
  } heard;
  lcm.subscribe(ch::Calibration("r0"), &Heard::On, &heard);
  auto drain = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  io::RobotCalibrationRecord record = testing_support::SampleCalibration();
  record.robot_id = "r0";
  record.calibrated_utime = 777;
  int64_t t = 5'000'000;
  {
    auto store = io::MapStore::Open(dir.Path("fleet.db"));
    ASSERT_TRUE(store);
    CalibrationService service(lcm, &server_signer, {1.0, keys, {}, store->get()});
    service.Tick(t);
    calibration_t unsigned_upload = bridge::ToLcm(record, t);
    lcm.publish(ch::kCalibrationUpload, &unsigned_upload);
    drain();
    EXPECT_EQ(service.rejected().Get("bad_signature"), 1);
    EXPECT_EQ(service.size(), 0u);
    calibration_t upload = bridge::ToLcm(record, t);
    bridge::Sign(&upload, *keys.Find(2), 1, t);
    lcm.publish(ch::kCalibrationUpload, &upload);
    drain();
    ASSERT_EQ(service.size(), 1u);
    service.Tick(t + 100'000);
    drain();
    ASSERT_EQ(heard.got.size(), 1u);
    EXPECT_EQ(heard.got[0].calibrated_utime, 777);
    EXPECT_EQ(bridge::CheckSignature(heard.got[0], keys, security::KeyRole::kServer), security::AuthVerdict::kOk);
    // An older calibration for the same robot is refused.
    record.calibrated_utime = 500;
    calibration_t older = bridge::ToLcm(record, t);
    bridge::Sign(&older, *keys.Find(2), 2, t);
    lcm.publish(ch::kCalibrationUpload, &older);
    drain();
    EXPECT_EQ(service.rejected().Get("old_calibration"), 1);
  }
  auto store = io::MapStore::Open(dir.Path("fleet.db"));
  ASSERT_TRUE(store);
  CalibrationService restarted(lcm, &server_signer, {1.0, keys, {}, store->get()});
  EXPECT_EQ(restarted.rejected().Total(), 0);
  ASSERT_NE(restarted.Find("r0"), nullptr);
  EXPECT_EQ(restarted.Find("r0")->calibrated_utime, 777);
  heard.got.clear();
  restarted.Tick(t + 2'000'000);
  drain();
  ASSERT_EQ(heard.got.size(), 1u);
  EXPECT_EQ(bridge::CheckSignature(heard.got[0], keys, security::KeyRole::kServer), security::AuthVerdict::kOk);
}

}  // namespace
}  // namespace sonarfleet::server
