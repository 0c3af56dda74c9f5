// sim-map --world FILE|NAME --out MAP.yaml [--laser]
// Writes a world's ground-truth map as a ROS map_server map (PNG): by default as a sonar
// sees it (walls, glass and table tops), with --laser as the laser sees it (the world's
// map). Until the calibration rig builds sonar maps, agents localize on the first.
#include <cstdio>

#include "core/common/flags.h"
#include "core/io/map_io.h"
#include "sim/engine/world.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"laser", "help"});
  if (flags.Has("help")) {
    std::printf("usage: sim-map --world FILE|NAME --out MAP.yaml [--laser] [--robots-dir DIR]\n");
    return 0;
  }
  const std::string world_arg = flags.String("world", "classroom");
  const std::string out = flags.String("out", "");
  const bool laser = flags.Bool("laser");
  const std::string robots_dir = flags.String("robots-dir", sim::DefaultRobotsDir());
  if (const std::string e = flags.Errors(); !e.empty() || out.empty()) {
    std::fprintf(stderr, "sim-map: %s\n", e.empty() ? "--out is required" : e.c_str());
    return 2;
  }
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_arg), {robots_dir});
  if (!world) {
    std::fprintf(stderr, "sim-map: %s\n", world.error().c_str());
    return 1;
  }
  io::SaveRosMapOptions options;
  options.format = io::RosMapImageFormat::kPng;
  const auto status = io::SaveRosMap(laser ? world->map : sim::SonarGroundTruthMap(*world), out, options);
  if (!status) {
    std::fprintf(stderr, "sim-map: %s\n", status.error().c_str());
    return 1;
  }
  return 0;
}
