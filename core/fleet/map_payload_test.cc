#include "core/fleet/map_payload.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace sonarfleet::fleet {
namespace {

grid::OccupancyGrid Map(int w, int h, uint32_t seed) {
  grid::GridGeometry g;
  g.resolution_m = 0.05;
  g.width = w;
  g.height = h;
  g.origin = {-1.0, 2.0, 0.0};
  grid::OccupancyGrid m(g);
  std::mt19937 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t r = rng() % 10;
      if (r < 6) m.SetProbability(x, y, 0.05);
      else if (r < 9) m.SetProbability(x, y, 0.95);  // else unknown
    }
  return m;
}

TEST(MapPayload, ChunksArriveInAnyOrderAndTheMapComesBackExactly) {
  const auto map = Map(400, 300, 1);
  const MapPayload p = EncodeMap(map, 3, "test", 4000);
  ASSERT_GT(p.chunks.size(), 3u);
  auto a = MapAssembler::Start(p.description);
  ASSERT_TRUE(a) << a.error();
  std::vector<int> order(p.chunks.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), std::mt19937(2));
  for (size_t k = 0; k + 1 < order.size(); ++k) ASSERT_TRUE(a->Add(order[k], p.chunks[order[k]]));
  EXPECT_FALSE(a->complete());
  EXPECT_EQ(a->Missing(), std::vector<int32_t>{order.back()});
  EXPECT_FALSE(a->Finish());
  ASSERT_TRUE(a->Add(order.back(), p.chunks[order.back()]));
  auto back = a->Finish();
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->geometry(), map.geometry());
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) ASSERT_EQ(back->State(x, y), map.State(x, y)) << x << "," << y;
}

TEST(MapPayload, CorruptOrForgedChunksAndDescriptionsAreRefused) {
  const MapPayload p = EncodeMap(Map(200, 200, 3), 1, "", 2000);
  auto a = MapAssembler::Start(p.description);
  ASSERT_TRUE(a);
  auto bad = p.chunks[0];
  bad[5] ^= 1;
  EXPECT_FALSE(a->Add(0, bad));
  EXPECT_FALSE(a->Add(0, std::vector<uint8_t>(p.chunks[0].begin(), p.chunks[0].end() - 1)));
  EXPECT_FALSE(a->Add(-1, p.chunks[0]));
  EXPECT_FALSE(a->Add(static_cast<int32_t>(p.chunks.size()), p.chunks[0]));
  EXPECT_TRUE(a->Add(0, p.chunks[0]));
  MapDescription d = p.description;
  d.raw_bytes += 1;
  EXPECT_FALSE(MapAssembler::Start(d));
  d = p.description;
  d.chunk_sha256.pop_back();
  EXPECT_FALSE(MapAssembler::Start(d));
  d = p.description;
  d.geometry.resolution_m = std::nan("");
  EXPECT_FALSE(MapAssembler::Start(d));
  // Hashes of the chunks right, of the whole wrong: refused at the end.
  d = p.description;
  d.sha256[0] ^= 1;
  auto b = MapAssembler::Start(d);
  ASSERT_TRUE(b);
  for (size_t i = 0; i < p.chunks.size(); ++i) ASSERT_TRUE(b->Add(static_cast<int32_t>(i), p.chunks[i]));
  EXPECT_FALSE(b->Finish());
}

}  // namespace
}  // namespace sonarfleet::fleet
