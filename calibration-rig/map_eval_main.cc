// map-eval [--worlds office,classroom] [--seed S] [--spacing M] [--passes 1|2] [--out-dir DIR]
//          [--max-sim-s S] [--occupied L] [--free L] [--free-at-echo W] [--arc-half-thickness M]
//          [--arc-on-free W] [--no-echo-clearing M]   (the mapper's options, for experiments)
// Sonar mapping with known poses in simulation (issue 3 item 5): the laser reference robot
// drives a covering route through each world; its sonar scans are mapped with the cone
// model (core/mapping/sonar_mapper.h) and its laser scans by ray casting, both with the
// simulator's TRUE poses (the SLAM trajectory replaces them once it exists), and both maps
// are compared with the world's ground truth as a sonar sees it. Writes per world
// DIR/<world>-sonar-map.{yaml,pgm} and DIR/<world>-maps.png (sonar | laser | ground truth)
// and prints, as the last stdout line, one JSON object keyed by world name
// (scripts/eval sonar-map).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "core/common/flags.h"
#include "core/common/split.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"
#include "core/mapping/laser_mapper.h"
#include "core/mapping/map_comparison.h"
#include "core/mapping/map_figure.h"
#include "core/mapping/sonar_mapper.h"
#include "sim/engine/coverage_run.h"

using namespace sonarfleet;

namespace {

std::vector<Eigen::Vector2d> Positions(const std::vector<mapping::StampedPose>& poses, double spacing_m) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : poses)
    if (out.empty() || (p.pose.translation() - out.back()).norm() >= spacing_m) out.push_back(p.pose.translation());
  return out;
}

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv);
  const auto worlds = Split(flags.String("worlds", "office,classroom"));
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double spacing = flags.Double("spacing", 1.5);
  const int passes = static_cast<int>(flags.Int("passes", 1));
  const std::string out_dir = flags.String("out-dir", "sonar-map");
  const std::string model_name = flags.String("model", "reference");
  const double max_sim_s = flags.Double("max-sim-s", sim::CoverageRunOptions().max_sim_time_s);
  mapping::SonarMapperOptions so;
  so.occupied_log_odds = flags.Double("occupied", so.occupied_log_odds);
  so.free_log_odds = flags.Double("free", so.free_log_odds);
  so.free_range_weight_at_echo = flags.Double("free-at-echo", so.free_range_weight_at_echo);
  so.arc_half_thickness_m = flags.Double("arc-half-thickness", so.arc_half_thickness_m);
  so.arc_weight_on_free = flags.Double("arc-on-free", so.arc_weight_on_free);
  so.max_occupied_range_m = flags.Double("max-occupied-range", so.max_occupied_range_m);
  so.no_echo_clearing_range_m = flags.Double("no-echo-clearing", so.no_echo_clearing_range_m);
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "map-eval: %s\n", e.c_str());
    return 2;
  }
  if (passes < 1 || passes > 2 || !(spacing > 0.5)) {
    std::fprintf(stderr, "map-eval: --passes must be 1 or 2 and --spacing above 0.5 m\n");
    return 2;
  }
  auto model = io::LoadRobotModel(sim::DefaultRobotsDir() + "/" + model_name + ".yaml");
  if (!model) {
    std::fprintf(stderr, "map-eval: %s\n", model.error().c_str());
    return 1;
  }
  if (!model->laser) {
    std::fprintf(stderr, "map-eval: robot model '%s' has no laser; the comparison needs one\n", model_name.c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::fprintf(stderr, "map-eval: mapping with the simulator's TRUE poses (not a SLAM trajectory yet)\n");
  std::string json = "{";
  for (const std::string& name : worlds) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(name), {sim::DefaultRobotsDir()});
    if (!world) {
      std::fprintf(stderr, "map-eval: %s\n", world.error().c_str());
      return 1;
    }
    sim::WorldRobot ref;
    ref.id = "ref";
    ref.model_name = model_name;
    ref.nominal = ref.truth = *model;
    ref.start = world->robots.empty() ? geometry::Pose2() : world->robots[0].start;
    sim::CoverageRunOptions co;
    co.seed = seed;
    co.goal_spacing_m = spacing;
    co.max_sim_time_s = max_sim_s;
    const auto t_drive = std::chrono::steady_clock::now();
    const sim::CoverageRunResult run = sim::RunCoverage(*world, ref, co);
    const double drive_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_drive).count();
    std::fprintf(stderr, "%-10s drove %.0f m in %.0f s of sim time (%.1f s CPU): %d/%d goals reached, %d collisions, %zu sonar scans, %zu laser scans\n",
                 name.c_str(), run.distance_m, run.sim_time_s, drive_s, run.goals_reached, run.goals, run.collisions,
                 run.sonar.size(), run.laser.size());
    const mapping::Trajectory trajectory(run.truth);
    const grid::GridGeometry& geometry = world->map.geometry();

    const auto t_map = std::chrono::steady_clock::now();
    const auto sonar = mapping::BuildSonarMap(geometry, *model, so, run.sonar, trajectory, passes);
    const double map_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_map).count();
    const auto one_pass = passes == 1 ? nullptr : mapping::BuildSonarMap(geometry, *model, so, run.sonar, trajectory, 1);
    mapping::LaserMapper laser(geometry, {});
    for (const auto& scan : run.laser) laser.Integrate(scan, trajectory);

    // References: the world as a sonar sees it (walls, glass, table tops) and as the laser
    // sees it (walls only); recall counts what was in line of sight within 4 m.
    const grid::OccupancyGrid sonar_truth = sim::SonarGroundTruthMap(*world);
    const auto positions = Positions(run.truth, 0.25);
    // What a sonar could echo from: in line of sight within its range and facing it within
    // its critical angle. The line-of-sight mask alone is reported too.
    const auto sonar_mask = mapping::VisibleMask(sonar_truth, positions, model->sonar.model.max_range_m,
                                                 model->sonar.model.critical_angle_rad);
    const auto sight_mask = mapping::VisibleMask(sonar_truth, positions, model->sonar.model.max_range_m);
    const auto laser_mask = mapping::VisibleMask(world->map, positions, model->laser->model.range_max_m);
    const auto s = mapping::CompareMaps(sonar->map(), sonar_truth, &sonar_mask);
    const auto l = mapping::CompareMaps(laser.map(), sonar_truth, &sonar_mask);
    const auto ll = mapping::CompareMaps(laser.map(), world->map, &laser_mask);
    const auto s1 = one_pass ? mapping::CompareMaps(one_pass->map(), sonar_truth, &sonar_mask) : s;
    const auto ss = mapping::CompareMaps(sonar->map(), sonar_truth, &sight_mask);
    if (!s || !l || !ll || !s1 || !ss) {
      std::fprintf(stderr, "map-eval: %s\n", (!s ? s : !l ? l : !ll ? ll : !s1 ? s1 : ss).error().c_str());
      return 1;
    }
    const auto& st = sonar->stats();
    std::fprintf(stderr,
                 "%-10s sonar map: F1 %.3f (precision %.3f, recall %.3f; one pass %.3f; line-of-sight mask %.3f), free agreement %.3f "
                 "(precision %.3f, recall %.3f); laser map: F1 %.3f against the sonar view, %.3f against the laser "
                 "view; %lld readings (%lld echoes, %lld no echo), %lld free updates withheld from grazing walls, "
                 "%lld cone rays stopped at known walls\n",
                 name.c_str(), s->f1, s->precision, s->recall, s1->f1, ss->f1, s->free_agreement, s->free_precision,
                 s->free_recall, l->f1, ll->f1, static_cast<long long>(st.readings), static_cast<long long>(st.echoes),
                 static_cast<long long>(st.no_echo), static_cast<long long>(st.cells_protected),
                 static_cast<long long>(st.rays_stopped));

    const std::string png = out_dir + "/" + name + "-maps.png";
    mapping::MapFigureOptions fo;
    fo.trajectory = positions;
    const cv::Mat figure = mapping::RenderMapPanels(
        {{&sonar->map(), "sonar, F1 " + Fmt("%.2f", s->f1)}, {&laser.map(), "laser, F1 " + Fmt("%.2f", l->f1)},
         {&sonar_truth, "ground truth (sonar view)"}},
        fo);
    if (cv::imwrite(png, figure))
      std::printf("wrote: %s\n", png.c_str());
    else
      std::fprintf(stderr, "map-eval: cannot write %s\n", png.c_str());
    const std::string errors_png = out_dir + "/" + name + "-sonar-errors.png";
    if (cv::imwrite(errors_png, mapping::RenderOccupiedErrors(sonar->map(), sonar_truth, &sonar_mask)))
      std::printf("wrote: %s\n", errors_png.c_str());
    const std::string yaml = out_dir + "/" + name + "-sonar-map.yaml";
    if (const auto saved = io::SaveRosMap(sonar->map(), yaml); saved)
      std::printf("wrote: %s\n", yaml.c_str());
    else
      std::fprintf(stderr, "map-eval: %s\n", saved.error().c_str());

    char buf[1024];
    std::snprintf(buf, sizeof(buf),
                  "%s\"%s\": {\"sonar_f1\": %.4f, \"laser_f1\": %.4f, \"free_agreement\": %.4f, "
                  "\"sonar_precision\": %.4f, \"sonar_recall\": %.4f, \"sonar_f1_one_pass\": %.4f, \"sonar_f1_line_of_sight\": %.4f, "
                  "\"laser_f1_laser_truth\": %.4f, \"laser_free_agreement\": %.4f, \"poses\": \"simulator truth\", "
                  "\"route_m\": %.1f, \"sim_s\": %.1f, \"goals_reached\": %d, \"goals\": %d, \"sonar_scans\": %zu, "
                  "\"sonar_map_cpu_s\": %.2f, \"passes\": %d}",
                  json.size() > 1 ? ", " : "", name.c_str(), s->f1, l->f1, s->free_agreement, s->precision, s->recall,
                  s1->f1, ss->f1, ll->f1, l->free_agreement, run.distance_m, run.sim_time_s, run.goals_reached, run.goals,
                  run.sonar.size(), map_s, passes);
    json += buf;
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}
