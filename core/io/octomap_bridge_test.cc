#include "core/io/octomap_bridge.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

using grid::CellState;
using grid::GridGeometry;
using grid::OccupancyGrid;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// 12 x 9 cells of 0.1 m, origin on the voxel lattice, every state; the border is known so
// that the tree's bounding box is the grid.
OccupancyGrid MakeGrid(double resolution_m = 0.1) {
  GridGeometry g;
  g.resolution_m = resolution_m;
  g.origin = geometry::Pose2(-1.0, 0.5, 0.0);
  g.width = 12;
  g.height = 9;
  OccupancyGrid grid(g);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const bool border = cx == 0 || cy == 0 || cx == g.width - 1 || cy == g.height - 1;
      const int pattern = (cx * 7 + cy * 3) % 5;
      if (border || pattern == 0) {
        grid.SetProbability(cx, cy, 0.99);
      } else if (pattern < 3) {
        grid.SetProbability(cx, cy, 0.02);
      }  // else unknown
    }
  }
  return grid;
}

void ExpectSameStates(const OccupancyGrid& a, const OccupancyGrid& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  int counts[3] = {0, 0, 0};
  for (int cy = 0; cy < a.height(); ++cy) {
    for (int cx = 0; cx < a.width(); ++cx) {
      EXPECT_EQ(a.State(cx, cy), b.State(cx, cy)) << "cell " << cx << "," << cy;
      ++counts[static_cast<int>(a.State(cx, cy))];
    }
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
}

TEST(OctomapBridgeTest, GridToTreeToGridKeepsStates) {
  const OccupancyGrid grid = MakeGrid();
  const HeightBand band{0.0, 0.5};
  const octomap::OcTree tree = GridToOcTree(grid, band, 0.1);
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.1);
  const OccupancyGrid back = OcTreeToGrid(tree, band, grid.geometry());
  EXPECT_TRUE(back.geometry() == grid.geometry());
  ExpectSameStates(grid, back);
}

TEST(OctomapBridgeTest, VoxelsFillExactlyTheBand) {
  const OccupancyGrid grid = MakeGrid();
  const octomap::OcTree tree = GridToOcTree(grid, HeightBand{0.0, 0.5}, 0.1);
  ASSERT_EQ(grid.State(0, 0), CellState::kOccupied);
  ASSERT_EQ(grid.State(2, 1), CellState::kFree);
  ASSERT_EQ(grid.State(3, 1), CellState::kUnknown);
  const Eigen::Vector2d occupied = grid.geometry().CellCenter(0, 0);
  const Eigen::Vector2d free = grid.geometry().CellCenter(2, 1);
  const Eigen::Vector2d unknown = grid.geometry().CellCenter(3, 1);
  for (double z : {0.05, 0.25, 0.45}) {  // the five voxel centres 0.05 .. 0.45 are inside
    const octomap::OcTreeNode* n = tree.search(occupied.x(), occupied.y(), z);
    ASSERT_NE(n, nullptr) << z;
    EXPECT_TRUE(tree.isNodeOccupied(n));
    n = tree.search(free.x(), free.y(), z);
    ASSERT_NE(n, nullptr) << z;
    EXPECT_FALSE(tree.isNodeOccupied(n));
    EXPECT_EQ(tree.search(unknown.x(), unknown.y(), z), nullptr);
  }
  for (double z : {-0.05, 0.55}) {  // just below and above
    EXPECT_EQ(tree.search(occupied.x(), occupied.y(), z), nullptr) << z;
    EXPECT_EQ(tree.search(free.x(), free.y(), z), nullptr) << z;
  }
}

TEST(OctomapBridgeTest, FinerVoxelsThanCellsRoundTrip) {
  const OccupancyGrid grid = MakeGrid(0.2);  // 4 voxel columns per cell
  const HeightBand band{0.0, 0.3};
  const OccupancyGrid back = OcTreeToGrid(GridToOcTree(grid, band, 0.1), band, grid.geometry());
  ExpectSameStates(grid, back);
}

TEST(OctomapBridgeTest, CoarserVoxelsThanCellsSampleTheColumnUnderEachCell) {
  // Cells of 0.05 m under voxels of 0.1 m: only cells (1, 1) and (3, 1) hold a voxel
  // column's centre (on their lower-left corner); the others read the column under their
  // own centre.
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(0.15f, 0.05f, 0.05f), false);
  GridGeometry g;
  g.resolution_m = 0.05;
  g.width = 4;
  g.height = 2;
  const OccupancyGrid grid = OcTreeToGrid(tree, HeightBand{0.0, 0.1}, g);
  for (int cy = 0; cy < 2; ++cy) {
    for (int cx = 0; cx < 4; ++cx) {
      EXPECT_EQ(grid.State(cx, cy), cx < 2 ? CellState::kOccupied : CellState::kFree)
          << cx << "," << cy;
    }
  }
}

TEST(OctomapBridgeTest, BandSelectsWhichVoxelsCount) {
  octomap::OcTree tree(0.1);
  // Column A: free in the band, an obstacle at 1.55 m above it.
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.25f), false);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 1.55f), true);
  // Column B: only the obstacle above the band.
  tree.updateNode(octomap::point3d(0.15f, 0.05f, 1.55f), true);
  // Column C: a free and an occupied voxel inside the band.
  tree.updateNode(octomap::point3d(0.25f, 0.05f, 0.05f), false);
  tree.updateNode(octomap::point3d(0.25f, 0.05f, 0.85f), true);
  // Column D: an obstacle whose centre is exactly the band's top (excluded) above free.
  tree.updateNode(octomap::point3d(0.35f, 0.05f, 0.05f), false);
  tree.updateNode(octomap::point3d(0.35f, 0.05f, 0.95f), true);
  GridGeometry g;
  g.resolution_m = 0.1;
  g.width = 4;
  g.height = 1;
  const OccupancyGrid grid = OcTreeToGrid(tree, HeightBand{0.0, 0.95}, g);
  EXPECT_EQ(grid.State(0, 0), CellState::kFree);
  EXPECT_EQ(grid.State(1, 0), CellState::kUnknown);
  EXPECT_EQ(grid.State(2, 0), CellState::kOccupied);
  EXPECT_EQ(grid.State(3, 0), CellState::kFree);
  // A band holding the obstacles.
  const OccupancyGrid high = OcTreeToGrid(tree, HeightBand{1.0, 2.0}, g);
  EXPECT_EQ(high.State(0, 0), CellState::kOccupied);
  EXPECT_EQ(high.State(1, 0), CellState::kOccupied);
  EXPECT_EQ(high.State(2, 0), CellState::kUnknown);
}

TEST(OctomapBridgeTest, PrunedLeavesCountForEveryColumnTheyCover) {
  // A free 0.8 m cube pruned into one leaf must make all 8 x 8 cells under it free.
  octomap::OcTree tree(0.1);
  for (int x = 0; x < 8; ++x) {
    for (int y = 0; y < 8; ++y) {
      for (int z = 0; z < 8; ++z) {
        tree.setNodeValue(octomap::point3d(0.05f + 0.1f * x, 0.05f + 0.1f * y, 0.05f + 0.1f * z),
                          tree.getClampingThresMinLog());
      }
    }
  }
  tree.prune();
  ASSERT_EQ(tree.getNumLeafNodes(), 1u);
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = geometry::Pose2(-0.2, -0.2, 0.0);
  g.width = 12;
  g.height = 12;
  const OccupancyGrid grid = OcTreeToGrid(tree, HeightBand{0.3, 0.4}, g);
  for (int cy = 0; cy < 12; ++cy) {
    for (int cx = 0; cx < 12; ++cx) {
      const bool inside = cx >= 2 && cx < 10 && cy >= 2 && cy < 10;
      EXPECT_EQ(grid.State(cx, cy), inside ? CellState::kFree : CellState::kUnknown)
          << cx << "," << cy;
    }
  }
}

TEST(OctomapBridgeTest, RotatedGridLandsWhereItsCellsAre) {
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = geometry::Pose2(1.0, 2.0, M_PI / 2);
  g.width = 3;
  g.height = 2;
  OccupancyGrid grid(g);
  grid.SetProbability(2, 0, 0.99);
  const HeightBand band{0.0, 0.2};
  const octomap::OcTree tree = GridToOcTree(grid, band, 0.1);
  const Eigen::Vector2d p = g.CellCenter(2, 0);  // (0.95, 2.25) after the quarter turn
  EXPECT_NEAR(p.x(), 0.95, 1e-12);
  EXPECT_NEAR(p.y(), 2.25, 1e-12);
  const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), 0.1);
  ASSERT_NE(n, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(n));
  EXPECT_EQ(tree.getNumLeafNodes(), 2u);  // the two voxels of that one column
  EXPECT_EQ(OcTreeToGrid(tree, band, g).State(2, 0), CellState::kOccupied);
}

TEST(OctomapBridgeTest, DerivedGeometryIsTheTreesBoundingBox) {
  const OccupancyGrid grid = MakeGrid();
  const HeightBand band{0.0, 0.5};
  const OccupancyGrid back = OcTreeToGrid(GridToOcTree(grid, band, 0.1), band);
  EXPECT_DOUBLE_EQ(back.geometry().resolution_m, 0.1);
  EXPECT_NEAR(back.geometry().origin.x, -1.0, 1e-12);
  EXPECT_NEAR(back.geometry().origin.y, 0.5, 1e-12);
  ExpectSameStates(grid, back);

  const OccupancyGrid empty = OcTreeToGrid(octomap::OcTree(0.1), band);
  EXPECT_EQ(empty.width(), 0);
  EXPECT_EQ(empty.height(), 0);
}

class BtFileTest : public ::testing::Test {
 protected:
  // Every test here works in the folder: stop at once if there is none.
  void SetUp() override { ASSERT_FALSE(dir_.path().empty()); }
  std::string Path(const std::string& name) const { return dir_.Path(name); }
  std::string Write(const std::string& name, const std::string& content) const {
    return dir_.Write(name, content);
  }
  static std::string ReadAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

  testing_support::ScratchDir dir_{"sonarfleet_octomap_"};
};

void ExpectSameLeaves(const octomap::OcTree& a, const octomap::OcTree& b) {
  EXPECT_EQ(a.getResolution(), b.getResolution());
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.getNumLeafNodes(), b.getNumLeafNodes());
  for (auto it = a.begin_leafs(), end = a.end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* n = b.search(it.getKey(), it.getDepth());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(a.isNodeOccupied(*it), b.isNodeOccupied(n));
  }
}

TEST_F(BtFileTest, WriteReadRoundTrip) {
  const OccupancyGrid grid = MakeGrid();
  const HeightBand band{0.0, 0.5};
  const octomap::OcTree tree = GridToOcTree(grid, band, 0.1);
  const Status written = WriteBt(tree, Path("map.bt"));
  ASSERT_TRUE(written.ok()) << written.error();
  EXPECT_THAT(ReadAll(Path("map.bt")), StartsWith("# Octomap OcTree binary file\n"));
  const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(Path("map.bt"));
  ASSERT_TRUE(read.ok()) << read.error();
  ExpectSameLeaves(tree, **read);
  ExpectSameStates(grid, OcTreeToGrid(**read, band, grid.geometry()));
}

TEST_F(BtFileTest, OctomapsOwnWriterAndReaderAgreeWithOurs) {
  octomap::OcTree tree = GridToOcTree(MakeGrid(), HeightBand{0.0, 0.5}, 0.1);
  ASSERT_TRUE(tree.writeBinary(Path("theirs.bt")));
  const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(Path("theirs.bt"));
  ASSERT_TRUE(read.ok()) << read.error();
  ExpectSameLeaves(tree, **read);

  ASSERT_TRUE(WriteBt(tree, Path("ours.bt")).ok());
  octomap::OcTree theirs(0.5);
  ASSERT_TRUE(theirs.readBinary(Path("ours.bt")));
  ExpectSameLeaves(tree, theirs);
}

TEST_F(BtFileTest, ResolutionSurvivesInFull) {
  octomap::OcTree tree(0.123456789012);
  tree.updateNode(octomap::point3d(1.f, 2.f, 3.f), true);
  ASSERT_TRUE(WriteBt(tree, Path("fine.bt")).ok());
  const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(Path("fine.bt"));
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ((*read)->getResolution(), 0.123456789012);
}

TEST_F(BtFileTest, EmptyTreeRoundTrip) {
  ASSERT_TRUE(WriteBt(octomap::OcTree(0.2), Path("empty.bt")).ok());
  const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(Path("empty.bt"));
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ((*read)->size(), 0u);
  EXPECT_EQ((*read)->getResolution(), 0.2);
}

void ExpectFailure(const std::string& path, const std::string& problem) {
  const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(path);
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.error(), StartsWith(path + ": "));
  EXPECT_THAT(read.error(), HasSubstr(problem));
}

TEST_F(BtFileTest, EveryTruncationIsAnError) {
  const octomap::OcTree tree = GridToOcTree(MakeGrid(), HeightBand{0.0, 0.5}, 0.1);
  ASSERT_TRUE(WriteBt(tree, Path("map.bt")).ok());
  const std::string full = ReadAll(Path("map.bt"));
  ASSERT_GT(full.size(), 200u);
  for (size_t n = 0; n < full.size(); ++n) {
    SCOPED_TRACE(n);
    const std::string path = Write("cut.bt", full.substr(0, n));
    const Result<std::unique_ptr<octomap::OcTree>> read = ReadBt(path);
    ASSERT_FALSE(read.ok());
    EXPECT_THAT(read.error(), StartsWith(path + ": "));
  }
  ExpectFailure(Write("cut.bt", full.substr(0, full.size() - 1)), "truncated");
}

TEST_F(BtFileTest, CorruptDataIsAnError) {
  const octomap::OcTree tree = GridToOcTree(MakeGrid(), HeightBand{0.0, 0.5}, 0.1);
  ASSERT_TRUE(WriteBt(tree, Path("map.bt")).ok());
  const std::string full = ReadAll(Path("map.bt"));
  const size_t data = full.find("data\n") + 5;
  // Every bit set: an endless tower of inner nodes, which OctoMap itself would follow.
  std::string ones = full;
  for (size_t i = data; i < ones.size(); ++i) ones[i] = '\xff';
  ExpectFailure(Write("ones.bt", ones), "corrupt node data");
  // Every bit clear: a root without children, against the header's node count.
  std::string zeros = full;
  for (size_t i = data; i < zeros.size(); ++i) zeros[i] = '\0';
  ExpectFailure(Write("zeros.bt", zeros), "corrupt");
  ExpectFailure(Write("long.bt", full + "xyz"), "3 unexpected bytes");
  std::string wrong_size = full;
  wrong_size.replace(wrong_size.find("size ") + 5, 1, "9");
  ExpectFailure(Write("size.bt", wrong_size), "corrupt");
  std::string bad_res = full;
  bad_res.replace(bad_res.find("res 0.1"), 7, "res -.1");
  ExpectFailure(Write("res.bt", bad_res), "'res'");
}

TEST_F(BtFileTest, OtherFilesAreErrors) {
  ExpectFailure(Path("missing.bt"), "does not exist");
  ExpectFailure(Write("empty.bt", ""), "not an OctoMap binary tree");
  ExpectFailure(Write("text.bt", "hello\nworld\n"), "not an OctoMap binary tree");

  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.f, 0.f, 0.f), true);
  ASSERT_TRUE(tree.write(Path("full.ot")));
  ExpectFailure(Path("full.ot"), "full OctoMap file (.ot)");

  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.f, 0.f, 0.f), true);
  ASSERT_TRUE(color.writeBinary(Path("color.bt")));
  ExpectFailure(Path("color.bt"), "holds a 'ColorOcTree', not an OcTree");

  ExpectFailure(Write("noid.bt", "# Octomap OcTree binary file\nsize 0\nres 0.1\ndata\n"),
                "no 'id'");
}

TEST_F(BtFileTest, WriteToMissingFolderIsAnError) {
  const std::string path = Path("no/such/map.bt");
  const Status s = WriteBt(octomap::OcTree(0.1), path);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error(), StartsWith(path + ": "));
}

}  // namespace
}  // namespace sonarfleet::io
