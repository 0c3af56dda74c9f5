#pragma once
// A simulated world: the map, what the map does not show (glass, table tops), and the
// robots with their nominal models, true parameters and start poses. Format: maps/README.md.
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"
#include "core/robot/robot_model.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::sim {

inline constexpr int kWorldFormatVersion = 1;

struct WorldRobot {
  std::string id;               // e.g. "r0"
  std::string model_name;       // config/robots/<model_name>.yaml
  robot::RobotModel nominal;    // what the robot's software believes
  robot::RobotModel truth;      // what the simulator uses
  geometry::Pose2 start;        // map frame
};

struct World {
  std::string name;
  std::string description;
  std::string map_yaml_path;  // resolved path of the ROS map_server YAML
  grid::OccupancyGrid map;
  std::vector<sensors::Segment> glass;   // laser-invisible, sonar-visible walls
  std::vector<sensors::Segment> tables;  // table-top edges: above the laser plane
  std::vector<WorldRobot> robots;
};

struct WorldLoadOptions {
  std::string robots_dir;  // where <model>.yaml files live (config/robots)
};

// Loads a world file; map paths are relative to the world file. Every problem names
// the file and the key.
Result<World> LoadWorld(const std::string& path, const WorldLoadOptions& options);

// What a sonar sees of the world as an occupancy grid: the map plus glass and table-top
// edges, drawn two cells thick. This is the ground-truth map for sonar localization
// until the calibration rig builds one from real sonar readings.
grid::OccupancyGrid SonarGroundTruthMap(const World& world);

// What the simulator's range sensors see: the map's distance field (unknown cells are
// solid), glass and table tops as segments. Robots (discs) are added per step.
sensors::RangeScene WorldScene(const World& world);

// How `robot`'s true parameters differ from its nominal model, as offsets (wheel radii and
// baseline in percent, each sonar's mount delta: true = nominal * delta): to give another
// robot the same truth (fleet-sim --true-like). ApplyOffsets(r.nominal, TrueOffsetsOf(r))
// gives r.truth back.
robot::TrueOffsets TrueOffsetsOf(const WorldRobot& robot);

// Every robot of `world` gets the true parameters of `like` (TrueOffsetsOf applied to its
// own nominal model). Fails naming the robot and sonar when a model lacks one of like's sonars.
Status GiveTrueParametersOf(const WorldRobot& like, World* world);

// The robot models directory of the source tree (config/robots).
std::string DefaultRobotsDir();

// The laser reference robot "ref" at `start`, with DefaultRobotsDir()'s model `model_name`
// as both its nominal and its true model (calibrated perfectly). Fails naming the file.
Result<WorldRobot> ReferenceRobot(const geometry::Pose2& start, const std::string& model_name = "reference");

// Resolves a world given as a path or as a name in maps/ ("classroom" ->
// maps/classroom.world.yaml).
std::string ResolveWorldPath(const std::string& name_or_path);

}  // namespace sonarfleet::sim
