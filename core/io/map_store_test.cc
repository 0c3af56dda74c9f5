#include "core/io/map_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>

#include "core/common/testing/scratch_dir.h"
#include "core/common/testing/test_grids.h"
#include "core/io/octomap_bridge.h"
#include "core/io/task_store.h"

namespace sonarfleet::io {
namespace {

fleet::MapPayload Payload(int64_t version, int wall_cells) {
  return fleet::EncodeMap(testing_support::WalledRoom(60, 40, wall_cells), version, "room v" + std::to_string(version));
}

Status Save(MapStore& store, const fleet::MapPayload& p, int64_t utime = 100) {
  return store.SaveMap(p.description, fleet::JoinChunks(p), "test", utime);
}

TEST(MapStoreTest, KeepsEveryVersionAcrossReopen) {
  testing_support::ScratchDir dir("map_store");
  const std::string db = dir.Path("fleet.db");
  const fleet::MapPayload v1 = Payload(1, 2), v2 = Payload(2, 4);
  {
    auto store = MapStore::Open(db);
    ASSERT_TRUE(store) << store.error();
    auto none = (*store)->Newest();
    ASSERT_TRUE(none);
    EXPECT_FALSE(*none);
    ASSERT_TRUE(Save(**store, v1));
    ASSERT_TRUE(Save(**store, v2, 200));
  }
  auto store = MapStore::Open(db);
  ASSERT_TRUE(store) << store.error();
  auto newest = (*store)->Newest();
  ASSERT_TRUE(newest && *newest);
  const StoredMap& m = **newest;
  EXPECT_EQ(m.description.version, 2);
  EXPECT_EQ(m.stored_utime, 200);
  EXPECT_EQ(m.description.description, "room v2");
  EXPECT_EQ(m.payload, fleet::JoinChunks(v2));
  EXPECT_TRUE(security::DigestsEqual(m.description.sha256.data(), v2.description.sha256.data()));
  auto grid = fleet::DecodePayload(m.description, m.payload);
  ASSERT_TRUE(grid) << grid.error();
  EXPECT_EQ(grid->geometry().width, 60);
  auto list = (*store)->List();
  ASSERT_TRUE(list);
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].version, 1);
  EXPECT_GT((*list)[1].octomap_bytes, 100);
  auto old = (*store)->Load(1);
  ASSERT_TRUE(old);
  EXPECT_EQ(old->payload, fleet::JoinChunks(v1));
  EXPECT_FALSE((*store)->Load(3));
}

TEST(MapStoreTest, OctomapOfAVersionReadsBackAsItsGrid) {
  testing_support::ScratchDir dir("map_store");
  auto store = MapStore::Open(dir.Path("fleet.db"));
  ASSERT_TRUE(store);
  const fleet::MapPayload v1 = Payload(1, 3);
  ASSERT_TRUE(Save(**store, v1));
  // The .bt next to the database is what is stored in it.
  auto tree = ReadBt(dir.Path("fleet.db.v1.bt"));
  ASSERT_TRUE(tree) << tree.error();
  auto bt = (*store)->OctomapBt(1);
  ASSERT_TRUE(bt);
  EXPECT_EQ(static_cast<uintmax_t>(bt->size()), std::filesystem::file_size(dir.Path("fleet.db.v1.bt")));
  const grid::OccupancyGrid room = testing_support::WalledRoom(60, 40, 3);
  const grid::OccupancyGrid back = OcTreeToGrid(**tree, HeightBand{}, room.geometry());
  int differ = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x) differ += back.State(x, y) != room.State(x, y);
  EXPECT_EQ(differ, 0);
}

TEST(MapStoreTest, RefusesOldVersionsAndCorruptPayloads) {
  testing_support::ScratchDir dir("map_store");
  auto store = MapStore::Open(dir.Path("fleet.db"));
  ASSERT_TRUE(store);
  ASSERT_TRUE(Save(**store, Payload(2, 2)));
  auto again = Save(**store, Payload(2, 3));
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().find("not above the stored version 2"), std::string::npos) << again.error();
  EXPECT_FALSE(Save(**store, Payload(1, 3)));
  fleet::MapPayload bad = Payload(3, 3);
  bad.chunks[0][5] ^= 0x40;
  auto corrupt = Save(**store, bad);
  ASSERT_FALSE(corrupt);
  EXPECT_NE(corrupt.error().find("SHA-256"), std::string::npos) << corrupt.error();
  auto list = (*store)->List();
  ASSERT_TRUE(list);
  EXPECT_EQ(list->size(), 1u);
}

TEST(MapStoreTest, LatestCalibrationPerRobot) {
  testing_support::ScratchDir dir("map_store");
  const std::string db = dir.Path("fleet.db");
  {
    auto store = MapStore::Open(db);
    ASSERT_TRUE(store);
    ASSERT_TRUE((*store)->SaveCalibration({"r1", 50, 1, {1, 2, 3}}));
    ASSERT_TRUE((*store)->SaveCalibration({"r0", 70, 2, {4}}));
    ASSERT_TRUE((*store)->SaveCalibration({"r1", 90, 3, {5, 6}}));
    ASSERT_TRUE((*store)->SaveCalibration({"r1", 90, 4, {9, 9}}));  // a repeat: kept as first stored
  }
  auto store = MapStore::Open(db);
  ASSERT_TRUE(store);
  auto latest = (*store)->LatestCalibrations();
  ASSERT_TRUE(latest) << latest.error();
  ASSERT_EQ(latest->size(), 2u);
  EXPECT_EQ((*latest)[0].robot_id, "r0");
  EXPECT_EQ((*latest)[1].calibrated_utime, 90);
  EXPECT_EQ((*latest)[1].message, (std::vector<uint8_t>{5, 6}));
}

TEST(MapStoreTest, SharesTheFileWithTheTaskStore) {
  testing_support::ScratchDir dir("map_store");
  const std::string db = dir.Path("fleet.db");
  auto tasks = TaskStore::Open(db);
  ASSERT_TRUE(tasks) << tasks.error();
  auto maps = MapStore::Open(db);
  ASSERT_TRUE(maps) << maps.error();
  EXPECT_TRUE(Save(**maps, Payload(1, 2)));
  auto tasks_again = TaskStore::Open(db);
  EXPECT_TRUE(tasks_again) << tasks_again.error();
}

TEST(MapStoreTest, OtherFormatVersionOrNotADatabaseIsNamed) {
  testing_support::ScratchDir dir("map_store");
  const std::string db = dir.Path("fleet.db");
  {
    auto store = MapStore::Open(db);
    ASSERT_TRUE(store);
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE map_store_meta SET value = '7'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  auto other = MapStore::Open(db);
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().find("format version 7"), std::string::npos) << other.error();
  const std::string junk = dir.Path("junk.db");
  { std::ofstream(junk) << "this is not a database, just text that is long enough to look like a header..."; }
  auto j = MapStore::Open(junk);
  ASSERT_FALSE(j);
  EXPECT_NE(j.error().find(junk), std::string::npos) << j.error();
}

}  // namespace
}  // namespace sonarfleet::io
