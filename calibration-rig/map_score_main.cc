// map-score --map MAP.yaml --world NAME|FILE [--trajectory FILE] [--errors OUT.png]
// Scores a map file (e.g. `calibration-rig map --out` on a rig-sim log) against the
// world's ground truth as a sonar sees it (sim::SonarGroundTruthMap), the way map-eval
// scores its in-process maps: occupied precision / recall / F1 within one cell and free
// agreement. With --trajectory (lines `timestamp_s x y theta`, the drive that built the
// map) recall counts only what a sonar could have seen from it. --errors writes the
// occupied errors figure (green found, red false occupied, blue missed). Prints one JSON
// object as the last stdout line.
#include <cstdio>

#include <opencv2/imgcodecs.hpp>

#include "core/common/flags.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"
#include "core/io/trajectory_io.h"
#include "core/mapping/map_comparison.h"
#include "core/mapping/map_figure.h"
#include "core/mapping/trajectory.h"
#include "sim/engine/world.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Bool("help")) {
    std::printf("usage: map-score --map MAP.yaml --world NAME|FILE [--trajectory FILE] [--errors OUT.png]\n");
    return 0;
  }
  const std::string map_path = flags.String("map", "");
  const std::string world_arg = flags.String("world", "");
  const std::string trajectory_path = flags.String("trajectory", "");
  const std::string errors_png = flags.String("errors", "");
  std::string usage = flags.Errors();
  if (usage.empty() && (map_path.empty() || world_arg.empty())) usage = "--map and --world are required";
  if (!usage.empty()) {
    std::fprintf(stderr, "map-score: %s\n", usage.c_str());
    return 2;
  }
  auto map = io::LoadRosMap(map_path);
  if (!map) {
    std::fprintf(stderr, "map-score: %s\n", map.error().c_str());
    return 1;
  }
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_arg), {sim::DefaultRobotsDir()});
  if (!world) {
    std::fprintf(stderr, "map-score: %s\n", world.error().c_str());
    return 1;
  }
  // The ground truth resampled onto the map's cells (nearest cell centre).
  const grid::OccupancyGrid truth_native = sim::SonarGroundTruthMap(*world);
  const grid::GridGeometry& g = map->grid.geometry();
  grid::OccupancyGrid truth(g, truth_native.options());
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const Eigen::Vector2i c = truth_native.geometry().WorldToCell(g.CellCenter(cx, cy));
      if (truth_native.geometry().Contains(c.x(), c.y())) truth.SetLogOdds(cx, cy, truth_native.LogOdds(c.x(), c.y()));
    }
  std::vector<uint8_t> mask;
  if (!trajectory_path.empty()) {
    auto poses = io::LoadTrajectory(trajectory_path);
    if (!poses) {
      std::fprintf(stderr, "map-score: %s\n", poses.error().c_str());
      return 1;
    }
    auto model = io::LoadRobotModel(sim::DefaultRobotsDir() + "/reference.yaml");
    if (!model) {
      std::fprintf(stderr, "map-score: %s\n", model.error().c_str());
      return 1;
    }
    const std::vector<Eigen::Vector2d> positions = mapping::SpacedPositions(*poses, 0.25);
    mask = mapping::VisibleMask(truth, positions, model->sonar.model.max_range_m, model->sonar.model.critical_angle_rad);
  }
  const auto* mask_ptr = mask.empty() ? nullptr : &mask;
  const auto s = mapping::CompareMaps(map->grid, truth, mask_ptr);
  if (!s) {
    std::fprintf(stderr, "map-score: %s\n", s.error().c_str());
    return 1;
  }
  if (!errors_png.empty() && !cv::imwrite(errors_png, mapping::RenderOccupiedErrors(map->grid, truth, mask_ptr))) {
    std::fprintf(stderr, "map-score: %s: cannot write\n", errors_png.c_str());
    return 1;
  }
  std::printf("{\"map\": \"%s\", \"world\": \"%s\", \"f1\": %.4f, \"precision\": %.4f, \"recall\": %.4f, "
              "\"free_agreement\": %.4f, \"occupied_cells\": %lld}\n",
              map_path.c_str(), world->name.c_str(), s->f1, s->precision, s->recall, s->free_agreement,
              static_cast<long long>(s->map_occupied));
  return 0;
}
