#include "sim/engine/world.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/common/robot_id.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"
#include "core/io/yaml_reader.h"

#ifndef SONARFLEET_SOURCE_DIR
#define SONARFLEET_SOURCE_DIR "."
#endif

namespace sonarfleet::sim {

namespace fs = std::filesystem;

namespace {

void ReadSegments(io::YamlMap& m, const std::string& key, bool tables, std::vector<sensors::Segment>* out,
                  io::YamlErrors* errors) {
  const YAML::Node list = m.Child(key);
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) {
    errors->Add(key, "expected a list");
    return;
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = key + "[" + std::to_string(i) + "]";
    io::YamlMap s(list[i], path, errors);
    std::vector<double> a, b;
    if (tables) {
      // A table top is an axis-aligned rectangle: its four edges.
      if (!io::ReadVector(s.Child("min"), path + ".min", 2, &a, errors) ||
          !io::ReadVector(s.Child("max"), path + ".max", 2, &b, errors))
        continue;
      const Eigen::Vector2d p0(a[0], a[1]), p2(b[0], b[1]), p1(b[0], a[1]), p3(a[0], b[1]);
      for (auto [u, v] : {std::pair{p0, p1}, {p1, p2}, {p2, p3}, {p3, p0}}) out->push_back({u, v, false});
    } else {
      if (!io::ReadVector(s.Child("from"), path + ".from", 2, &a, errors) ||
          !io::ReadVector(s.Child("to"), path + ".to", 2, &b, errors))
        continue;
      out->push_back({{a[0], a[1]}, {b[0], b[1]}, false});
    }
  }
}

}  // namespace

grid::OccupancyGrid SonarGroundTruthMap(const World& world) {
  grid::OccupancyGrid map = world.map;
  const auto& g = map.geometry();
  const float occupied = map.options().log_odds_max;
  for (const auto* list : {&world.glass, &world.tables}) {
    for (const sensors::Segment& s : *list) {
      const double len = (s.b - s.a).norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.5 * g.resolution_m))));
      for (int k = 0; k <= steps; ++k) {
        const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(k) / steps);
        const Eigen::Vector2i c = g.WorldToCell(p);
        // Two cells thick, so rays cannot slip through diagonally.
        for (int dx = 0; dx <= 1; ++dx)
          for (int dy = 0; dy <= 1; ++dy)
            if (g.Contains(c.x() + dx, c.y() + dy)) map.SetLogOdds(c.x() + dx, c.y() + dy, occupied);
      }
    }
  }
  return map;
}

sensors::RangeScene WorldScene(const World& world) {
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;  // unexplored space is solid: nothing drives or sees through it
  std::vector<sensors::Segment> segments = world.glass;
  segments.insert(segments.end(), world.tables.begin(), world.tables.end());
  return sensors::RangeScene(grid::DistanceField(world.map, df), std::move(segments));
}

std::string DefaultRobotsDir() { return std::string(SONARFLEET_SOURCE_DIR) + "/config/robots"; }

Result<WorldRobot> ReferenceRobot(const geometry::Pose2& start, const std::string& model_name) {
  auto model = io::LoadRobotModel(DefaultRobotsDir() + "/" + model_name + ".yaml");
  if (!model) return Result<WorldRobot>::Failure(model.error());
  WorldRobot r;
  r.id = "ref";
  r.model_name = model_name;
  r.nominal = r.truth = *model;
  r.start = start;
  return r;
}

std::string ResolveWorldPath(const std::string& name) {
  if (fs::exists(name)) return name;
  return std::string(SONARFLEET_SOURCE_DIR) + "/maps/" + name + ".world.yaml";
}

Result<World> LoadWorld(const std::string& path, const WorldLoadOptions& options) {
  auto root = io::LoadYamlFile(path);
  if (!root) return Result<World>::Failure(root.error());
  io::YamlErrors errors(path);
  World world;
  std::string map_file;
  struct RobotEntry {
    std::string path;
    robot::TrueOffsets offsets;
  };
  std::vector<RobotEntry> entries;
  {
    io::YamlMap m(*root, "", &errors);
    int version = 0;
    if (m.Required("format_version", &version) && version != kWorldFormatVersion)
      errors.Add("format_version", "unsupported version " + std::to_string(version));
    m.Required("name", &world.name);
    m.Optional("description", &world.description);
    m.Required("map", &map_file);
    ReadSegments(m, "glass", false, &world.glass, &errors);
    ReadSegments(m, "tables", true, &world.tables, &errors);
    const YAML::Node robots = m.Child("robots");
    if (!robots.IsSequence() || robots.size() == 0) {
      errors.Add("robots", "expected a non-empty list of robots");
    } else {
      std::set<std::string> ids;
      for (size_t i = 0; i < robots.size(); ++i) {
        const std::string rp = "robots[" + std::to_string(i) + "]";
        io::YamlMap r(robots[i], rp, &errors);
        WorldRobot wr;
        RobotEntry e{rp, {}};
        r.Required("id", &wr.id);
        r.Required("model", &wr.model_name);
        io::ReadPoseDeg(r.Child("start"), rp + ".start", &wr.start, &errors);
        if (r.Has("true")) e.offsets = io::ReadTrueOffsets(r.Child("true"), rp + ".true", &errors);
        else r.Child("true");
        if (!IsValidRobotId(wr.id))
          errors.Add(rp + ".id", "robot id '" + wr.id + "' must match [A-Za-z0-9-]{1,32}");
        else if (!ids.insert(wr.id).second)
          errors.Add(rp + ".id", "duplicate robot id '" + wr.id + "'");
        world.robots.push_back(wr);
        entries.push_back(e);
      }
    }
  }
  if (!errors.empty()) return Result<World>::Failure(errors.ToString());

  world.map_yaml_path = (fs::path(path).parent_path() / map_file).string();
  auto map = io::LoadRosMap(world.map_yaml_path);
  if (!map) return Result<World>::Failure(path + ": map: " + map.error());
  world.map = std::move(map->grid);

  std::map<std::string, robot::RobotModel> models;
  for (size_t i = 0; i < world.robots.size(); ++i) {
    WorldRobot& wr = world.robots[i];
    auto it = models.find(wr.model_name);
    if (it == models.end()) {
      auto model = io::LoadRobotModel(options.robots_dir + "/" + wr.model_name + ".yaml");
      if (!model) return Result<World>::Failure(path + ": " + entries[i].path + ".model: " + model.error());
      it = models.emplace(wr.model_name, *model).first;
    }
    wr.nominal = it->second;
    auto truth = robot::ApplyOffsets(wr.nominal, entries[i].offsets);
    if (!truth) return Result<World>::Failure(path + ": " + entries[i].path + ".true: " + truth.error());
    wr.truth = *truth;
  }
  return world;
}

robot::TrueOffsets TrueOffsetsOf(const WorldRobot& r) {
  robot::TrueOffsets o;
  const auto& n = r.nominal.kinematics;
  const auto& t = r.truth.kinematics;
  o.wheel_radius_left_pct = (t.wheel_radius_left_m / n.wheel_radius_left_m - 1.0) * 100.0;
  o.wheel_radius_right_pct = (t.wheel_radius_right_m / n.wheel_radius_right_m - 1.0) * 100.0;
  o.baseline_pct = (t.baseline_m / n.baseline_m - 1.0) * 100.0;
  for (const auto& tm : r.truth.sonar.mounts)
    for (const auto& nm : r.nominal.sonar.mounts)
      if (nm.index == tm.index) o.sonars.push_back({tm.index, nm.pose.Inverse() * tm.pose});
  return o;
}

Status GiveTrueParametersOf(const WorldRobot& like, World* world) {
  const robot::TrueOffsets offsets = TrueOffsetsOf(like);
  for (WorldRobot& r : world->robots) {
    auto truth = robot::ApplyOffsets(r.nominal, offsets);
    if (!truth) return Status::Failure("robot " + r.id + " cannot have the true parameters of " + like.id + ": " + truth.error());
    // Only what the calibration estimates; footprint, limits, slip and sensors stay r's own.
    r.truth.kinematics = truth->kinematics;
    r.truth.sonar.mounts = truth->sonar.mounts;
  }
  return OkStatus();
}

}  // namespace sonarfleet::sim
