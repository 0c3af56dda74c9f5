#include "core/io/octomap_bridge.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/io/number_text.h"

namespace sonarfleet::io {

namespace {

using octomap::OcTree;
using octomap::OcTreeKey;

constexpr char kBinaryHeader[] = "# Octomap OcTree binary file";
constexpr char kFullHeader[] = "# Octomap OcTree file";

// An inclusive range of keys along one axis; empty when lo > hi.
struct KeyRange {
  int lo = 0;
  int hi = -1;
  bool empty() const { return lo > hi; }
  int size() const { return empty() ? 0 : hi - lo + 1; }
};

int MaxKey(const OcTree& tree) { return (1 << tree.getTreeDepth()) - 1; }
int CenterKey(const OcTree& tree) { return 1 << (tree.getTreeDepth() - 1); }

// Key of the voxel containing coordinate `c` along one axis, as OcTree::coordToKey() computes
// it, but clamped to the tree's range instead of wrapping around.
int KeyOf(const OcTree& tree, double c) {
  const double factor = 1.0 / tree.getResolution();  // OctoMap's resolution_factor
  const double k = std::floor(std::clamp(c * factor, -1e9, 1e9)) + CenterKey(tree);
  return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(MaxKey(tree))));
}

double Center(const OcTree& tree, int key) {
  return tree.keyToCoord(static_cast<octomap::key_type>(key));
}

// Keys of the voxels whose centre z is in [z_min_m, z_max_m).
KeyRange BandKeys(const OcTree& tree, const HeightBand& band) {
  KeyRange r{KeyOf(tree, band.z_min_m), KeyOf(tree, band.z_max_m)};
  if (Center(tree, r.lo) < band.z_min_m) ++r.lo;
  if (Center(tree, r.hi) >= band.z_max_m) --r.hi;
  return r;
}

// Keys of the voxel columns that can have their centre in the (possibly rotated) grid.
std::array<KeyRange, 2> GridKeys(const OcTree& tree, const grid::GridGeometry& geometry) {
  const double w = geometry.width_m(), h = geometry.height_m();
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                        Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    const Eigen::Vector2d p = geometry.origin * corner;
    min_x = std::min(min_x, p.x());
    min_y = std::min(min_y, p.y());
    max_x = std::max(max_x, p.x());
    max_y = std::max(max_y, p.y());
  }
  return {KeyRange{KeyOf(tree, min_x), KeyOf(tree, max_x)},
          KeyRange{KeyOf(tree, min_y), KeyOf(tree, max_y)}};
}

// The finest-level keys a leaf covers along one axis: iterator keys are node centres,
// a node at depth d spans 2 * (32768 >> d) finest keys.
KeyRange LeafSpan(const OcTree& tree, unsigned depth, int key) {
  if (static_cast<int>(depth) >= static_cast<int>(tree.getTreeDepth())) return {key, key};
  const int half = CenterKey(tree) >> depth;
  return {key - half, key + half - 1};
}

KeyRange Intersect(const KeyRange& a, const KeyRange& b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

// Walks OctoMap's binary node stream (two bytes per inner node, two bits per child:
// 00 none, 10 free leaf, 01 occupied leaf, 11 inner, children in order 0..7) the way
// OccupancyOcTreeBase::readBinaryNode() does, but bounded by the data and the tree depth.
class NodeStreamChecker {
 public:
  NodeStreamChecker(std::string_view data, int max_depth) : data_(data), max_depth_(max_depth) {}

  // Empty on success; num_nodes() then counts the root and every child.
  std::string Check() {
    std::string problem = Node(0);
    if (problem.empty() && offset_ != data_.size()) {
      problem = "corrupt: " + std::to_string(data_.size() - offset_) +
                " unexpected bytes after the tree data";
    }
    return problem;
  }
  long long num_nodes() const { return num_nodes_; }

 private:
  std::string Node(int depth) {
    if (offset_ + 2 > data_.size()) {
      return "node data ends after " + std::to_string(data_.size()) + " bytes (truncated)";
    }
    const auto first = static_cast<uint8_t>(data_[offset_]);
    const auto second = static_cast<uint8_t>(data_[offset_ + 1]);
    offset_ += 2;
    bool inner[8];
    for (int i = 0; i < 8; ++i) {
      const uint8_t byte = i < 4 ? first : second;
      const int bit = 2 * (i % 4);
      const bool b0 = (byte >> bit) & 1, b1 = (byte >> (bit + 1)) & 1;
      inner[i] = b0 && b1;
      num_nodes_ += b0 || b1;
    }
    for (int i = 0; i < 8; ++i) {
      if (!inner[i]) continue;
      if (depth + 1 >= max_depth_) {
        return "corrupt node data: inner nodes deeper than " + std::to_string(max_depth_) +
               " levels";
      }
      std::string problem = Node(depth + 1);
      if (!problem.empty()) return problem;
    }
    return {};
  }

  std::string_view data_;
  int max_depth_;
  size_t offset_ = 0;
  long long num_nodes_ = 1;  // the root
};

Result<std::unique_ptr<OcTree>> ReadBtOrFail(const std::string& path) {
  using R = Result<std::unique_ptr<OcTree>>;
  auto fail = [&path](const std::string& problem) { return R::Failure(path + ": " + problem); };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return fail("does not exist");
  if (std::filesystem::is_directory(path, ec)) return fail("is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot be opened");
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return fail("read error");

  // The header, as AbstractOcTree::readHeader() reads it: keyword lines up to "data".
  size_t pos = 0;
  auto next_line = [&content, &pos](std::string* line) {
    if (pos >= content.size()) return false;
    const size_t end = std::min(content.find('\n', pos), content.size());
    *line = content.substr(pos, end - pos);
    pos = std::min(end + 1, content.size());
    return true;
  };
  std::string line;
  if (!next_line(&line) || line.rfind(kBinaryHeader, 0) != 0) {
    if (line.rfind(kFullHeader, 0) == 0) {
      return fail("is a full OctoMap file (.ot), not a binary tree (.bt)");
    }
    return fail("is not an OctoMap binary tree (.bt): the first line is not '" +
                std::string(kBinaryHeader) + "'");
  }
  std::string id;
  double resolution = 0.0;
  long long size = -1;
  bool data_found = false;
  while (!data_found && next_line(&line)) {
    std::istringstream fields(line);
    std::string keyword;
    if (!(fields >> keyword) || keyword[0] == '#') continue;
    if (keyword == "data") {
      data_found = true;
    } else if (keyword == "id") {
      fields >> id;
    } else if (keyword == "res") {
      if (!(fields >> resolution)) resolution = 0.0;
    } else if (keyword == "size") {
      if (!(fields >> size)) size = -1;
    }  // OctoMap skips other keywords, and so do we
  }
  if (!data_found) return fail("the header ends before its 'data' line (truncated?)");
  if (id == "1") id = "OcTree";  // OctoMap's deprecated id
  if (id.empty()) return fail("the header has no 'id'");
  if (id != "OcTree") return fail("holds a '" + id + "', not an OcTree");
  if (!(std::isfinite(resolution) && resolution > 0.0)) {
    return fail("the header has no valid 'res' (a positive resolution)");
  }
  if (size < 0) return fail("the header has no valid 'size'");

  const std::string_view data = std::string_view(content).substr(pos);
  auto tree = std::make_unique<OcTree>(resolution);
  if (size == 0) {
    if (!data.empty()) {
      return fail("corrupt: an empty tree followed by " + std::to_string(data.size()) + " bytes");
    }
    return R(std::move(tree));
  }
  NodeStreamChecker checker(data, static_cast<int>(tree->getTreeDepth()));
  const std::string problem = checker.Check();
  if (!problem.empty()) return fail(problem);
  if (checker.num_nodes() != size) {
    return fail("corrupt: the header says " + std::to_string(size) + " nodes, the data holds " +
                std::to_string(checker.num_nodes()));
  }
  std::istringstream stream(content);
  if (!tree->readBinary(stream) || static_cast<long long>(tree->size()) != size) {
    return fail("OctoMap could not read the tree");
  }
  return R(std::move(tree));
}

}  // namespace

octomap::OcTree GridToOcTree(const grid::OccupancyGrid& grid, const HeightBand& band,
                             double octree_resolution_m) {
  assert(octree_resolution_m > 0.0 && band.z_min_m < band.z_max_m);
  OcTree tree(octree_resolution_m);
  const KeyRange z = BandKeys(tree, band);
  if (z.empty() || grid.geometry().num_cells() <= 0) return tree;
  const float occupied_log_odds = tree.getClampingThresMaxLog();
  const float free_log_odds = tree.getClampingThresMinLog();
  const grid::GridGeometry& geometry = grid.geometry();
  const std::array<KeyRange, 2> xy = GridKeys(tree, geometry);
  for (int kx = xy[0].lo; kx <= xy[0].hi; ++kx) {
    for (int ky = xy[1].lo; ky <= xy[1].hi; ++ky) {
      const Eigen::Vector2i c = geometry.WorldToCell({Center(tree, kx), Center(tree, ky)});
      const grid::CellState state = grid.State(c.x(), c.y());  // unknown outside the grid
      if (state == grid::CellState::kUnknown) continue;
      const float value = state == grid::CellState::kOccupied ? occupied_log_odds : free_log_odds;
      for (int kz = z.lo; kz <= z.hi; ++kz) {
        // Lazy: inner nodes are updated once at the end.
        tree.setNodeValue(OcTreeKey(kx, ky, kz), value, /*lazy_eval=*/true);
      }
    }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

grid::OccupancyGrid OcTreeToGrid(const octomap::OcTree& tree, const HeightBand& band,
                                 const grid::GridGeometry& geometry,
                                 const grid::OccupancyGridOptions& options) {
  grid::OccupancyGrid grid(geometry, options);
  const KeyRange z = BandKeys(tree, band);
  if (z.empty() || geometry.num_cells() <= 0 || tree.size() == 0) return grid;

  // The cell each voxel column's centre falls in (-1: none).
  const std::array<KeyRange, 2> xy = GridKeys(tree, geometry);
  const int nx = xy[0].size(), ny = xy[1].size();
  std::vector<int> cell_of(static_cast<size_t>(nx) * ny, -1);
  enum : uint8_t { kHasColumn = 1, kKnown = 2, kOccupied = 4 };
  std::vector<uint8_t> flags(static_cast<size_t>(geometry.num_cells()), 0);
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const Eigen::Vector2i c =
          geometry.WorldToCell({Center(tree, xy[0].lo + ix), Center(tree, xy[1].lo + iy)});
      if (!geometry.Contains(c)) continue;
      const int cell = geometry.Index(c.x(), c.y());
      cell_of[static_cast<size_t>(ix) * ny + iy] = cell;
      flags[cell] |= kHasColumn;
    }
  }

  const OcTreeKey min_key(xy[0].lo, xy[1].lo, z.lo), max_key(xy[0].hi, xy[1].hi, z.hi);
  for (auto it = tree.begin_leafs_bbx(min_key, max_key), end = tree.end_leafs_bbx(); it != end;
       ++it) {
    const OcTreeKey key = it.getKey();
    const unsigned depth = it.getDepth();
    // The iterator also returns leaves that only touch the box: clip exactly.
    const KeyRange sx = Intersect(LeafSpan(tree, depth, key[0]), xy[0]);
    const KeyRange sy = Intersect(LeafSpan(tree, depth, key[1]), xy[1]);
    const KeyRange sz = Intersect(LeafSpan(tree, depth, key[2]), z);
    if (sx.empty() || sy.empty() || sz.empty()) continue;
    const uint8_t mark = kKnown | (tree.isNodeOccupied(*it) ? kOccupied : 0);
    for (int kx = sx.lo; kx <= sx.hi; ++kx) {
      for (int ky = sy.lo; ky <= sy.hi; ++ky) {
        const int cell = cell_of[static_cast<size_t>(kx - xy[0].lo) * ny + (ky - xy[1].lo)];
        if (cell >= 0) flags[cell] |= mark;
      }
    }
  }

  for (int cy = 0; cy < geometry.height; ++cy) {
    for (int cx = 0; cx < geometry.width; ++cx) {
      uint8_t& f = flags[geometry.Index(cx, cy)];
      if (!(f & kHasColumn)) {
        // Voxels coarser than cells: the column under the cell centre decides.
        const Eigen::Vector2d centre = geometry.CellCenter(cx, cy);
        const int kx = KeyOf(tree, centre.x()), ky = KeyOf(tree, centre.y());
        for (int kz = z.lo; kz <= z.hi && !(f & kOccupied); ++kz) {
          const octomap::OcTreeNode* node = tree.search(OcTreeKey(kx, ky, kz));
          if (node) f |= kKnown | (tree.isNodeOccupied(node) ? kOccupied : 0);
        }
      }
      if (f & kOccupied) {
        grid.SetLogOdds(cx, cy, options.log_odds_max);
      } else if (f & kKnown) {
        grid.SetLogOdds(cx, cy, options.log_odds_min);
      }
    }
  }
  return grid;
}

grid::OccupancyGrid OcTreeToGrid(const octomap::OcTree& tree, const HeightBand& band,
                                 const grid::OccupancyGridOptions& options) {
  grid::GridGeometry geometry;
  geometry.resolution_m = tree.getResolution();
  // Exact integer bounds from the leaves' key spans (OctoMap's metric bounds are floats).
  KeyRange x{MaxKey(tree) + 1, -1}, y{MaxKey(tree) + 1, -1};
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const KeyRange sx = LeafSpan(tree, it.getDepth(), it.getKey()[0]);
    const KeyRange sy = LeafSpan(tree, it.getDepth(), it.getKey()[1]);
    x = {std::min(x.lo, sx.lo), std::max(x.hi, sx.hi)};
    y = {std::min(y.lo, sy.lo), std::max(y.hi, sy.hi)};
  }
  if (!x.empty() && !y.empty()) {
    geometry.origin = geometry::Pose2((x.lo - CenterKey(tree)) * geometry.resolution_m,
                                      (y.lo - CenterKey(tree)) * geometry.resolution_m, 0.0);
    geometry.width = x.size();
    geometry.height = y.size();
  }
  return OcTreeToGrid(tree, band, geometry, options);
}

Status WriteBt(const octomap::OcTree& tree, const std::string& path) {
  try {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) return Status::Failure(path + ": cannot open for writing");
    // AbstractOccupancyOcTree::writeBinaryConst()'s header, with the resolution in full.
    out << kBinaryHeader << "\n"
        << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
        << "id " << tree.getTreeType() << "\n"
        << "size " << tree.size() << "\n"
        << "res " << ShortestDouble(tree.getResolution()) << "\n"
        << "data\n";
    tree.writeBinaryData(out);
    out.close();
    if (!out) return Status::Failure(path + ": write error");
    return OkStatus();
  } catch (const std::exception& e) {
    return Status::Failure(path + ": " + e.what());
  }
}

Result<std::unique_ptr<octomap::OcTree>> ReadBt(const std::string& path) {
  try {
    return ReadBtOrFail(path);
  } catch (const std::exception& e) {
    return Result<std::unique_ptr<OcTree>>::Failure(path + ": " + e.what());
  }
}

}  // namespace sonarfleet::io
