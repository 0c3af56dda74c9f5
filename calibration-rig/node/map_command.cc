#include "calibration-rig/node/map_command.h"

#include "calibration-rig/node/rig_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>
#include <string>
#include <vector>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/counters.h"
#include "core/common/flags.h"
#include "core/io/map_io.h"
#include "core/io/octomap_bridge.h"
#include "core/io/robot_model_io.h"
#include "core/io/trajectory_io.h"
#include "core/mapping/drive_navigation_map.h"
#include "core/mapping/navigation_map.h"
#include "core/mapping/sonar_mapper.h"
#include "sim/engine/world.h"

namespace sonarfleet::rig {

namespace {

namespace ch = bridge::channels;

constexpr char kUsage[] =
    "usage: calibration-rig map --log IN.lcmlog --trajectory FILE --robot ID [--model NAME|PATH.yaml]\n"
    "           [--calibration CAL.yaml] --out MAP.yaml [--laser-out MAP.yaml] [--octomap MAP.bt] [--report FILE.json]\n"
    "           [--sonar-out MAP.yaml] [--resolution M] [--passes 1|2|3] [--arc-half-thickness M]\n"
    "           [--arc-support-window CELLS]\n"
    "Builds the sonar map of robot ID from the SONAR_<ID> scans of an LCM log, placing each reading\n"
    "at the trajectory's pose at its firing time (lines `timestamp_s x y theta`, e.g. from\n"
    "`calibration-rig slam --trajectory`) with the sonar mounts of the robot model (default:\n"
    "config/robots/reference.yaml) and, with --calibration, the robot's calibration (from\n"
    "`calibration-rig calibrate --out`) applied to it. LASER_<ID> scans,\n"
    "if any, make a laser map and, with it, the navigation map written to --out: the laser's walls and\n"
    "free space, the sonar's obstacles the laser cannot see (glass; table tops, closed over the legs the\n"
    "laser sees), nothing where the rig drove (core/mapping/navigation_map.h). Without laser scans --out\n"
    "is the sonar map; --sonar-out writes the sonar map as well. --passes N maps the sonar N times, each\n"
    "pass placing every echo where the previous pass's arcs cross (default 3). --arc-half-thickness and\n"
    "--arc-support-window set the sonar map's mapper (core/mapping/sonar_mapper.h) for experiments; the\n"
    "navigation map's sonar layer keeps its own (mapping::NavigationSonarMapperOptions).\n"
    "Maps are ROS map_server files with a format version.\n";

// Progress on stderr as a bar that redraws itself, at most every percent.
class Progress {
 public:
  explicit Progress(const char* what) : what_(what) {}
  void Update(double fraction) {
    const int pct = std::clamp(static_cast<int>(fraction * 100.0), 0, 100);
    if (pct == last_) return;
    last_ = pct;
    std::fprintf(stderr, "\r%-16s [%-40s] %3d%%", what_, std::string(static_cast<size_t>(pct * 40 / 100), '#').c_str(), pct);
    if (pct == 100) std::fprintf(stderr, "\n");
  }

 private:
  const char* what_;
  int last_ = -1;
};

template <typename Msg, typename Out>
bool Convert(const lcm::LogEvent& ev, Counters* rejected, Out* out) {
  Msg msg;
  if (msg.decode(ev.data, 0, ev.datalen) < 0) {
    rejected->Increment(ev.channel + ":undecodable");
    return false;
  }
  auto converted = bridge::FromLcm(msg);
  if (!converted) {
    rejected->Increment(ev.channel + ":malformed");
    return false;
  }
  *out = std::move(*converted);
  return true;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

int64_t CountState(const grid::OccupancyGrid& g, grid::CellState state) {
  int64_t n = 0;
  for (int cy = 0; cy < g.height(); ++cy)
    for (int cx = 0; cx < g.width(); ++cx) n += g.State(cx, cy) == state;
  return n;
}

}  // namespace

int RunMap(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Bool("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  const std::string log_path = flags.String("log", "");
  const std::string trajectory_path = flags.String("trajectory", "");
  const std::string robot_id = flags.String("robot", "");
  const std::string model_arg = flags.String("model", "reference");
  const std::string calibration_path = flags.String("calibration", "");
  const std::string out_path = flags.String("out", "");
  const std::string laser_out = flags.String("laser-out", "");
  const std::string sonar_out = flags.String("sonar-out", "");
  const std::string octomap_path = flags.String("octomap", "");
  const std::string report_path = flags.String("report", "");
  const double resolution = flags.Double("resolution", 0.05);
  const int passes = static_cast<int>(flags.Int("passes", 3));
  mapping::SonarMapperOptions options;
  options.arc_half_thickness_m = flags.Double("arc-half-thickness", options.arc_half_thickness_m);
  options.arc_support_window_cells =
      static_cast<int>(flags.Int("arc-support-window", options.arc_support_window_cells));
  std::string usage_error = flags.Errors();
  if (usage_error.empty()) {
    if (log_path.empty() || trajectory_path.empty() || robot_id.empty() || out_path.empty())
      usage_error = "--log, --trajectory, --robot and --out are required";
    else if (!ch::IsValidRobotId(robot_id))
      usage_error = "--robot '" + robot_id + "' is not a robot id ([A-Za-z0-9-]{1,32})";
    else if (!(resolution >= 0.01 && resolution <= 1.0))
      usage_error = "--resolution must be between 0.01 and 1 m";
    else if (passes < 1 || passes > 3)
      usage_error = "--passes must be 1, 2 or 3";
    else if (!(options.arc_half_thickness_m > 0.0 && options.arc_half_thickness_m <= 0.5))
      usage_error = "--arc-half-thickness must be above 0 and at most 0.5 m";
    else if (options.arc_support_window_cells < 0 || options.arc_support_window_cells > 5)
      usage_error = "--arc-support-window must be 0 to 5 cells";
  }
  if (!usage_error.empty()) {
    std::fprintf(stderr, "calibration-rig map: %s\n%s", usage_error.c_str(), kUsage);
    return 2;
  }

  auto model = LoadRigModel(model_arg, calibration_path);
  if (!model) {
    std::fprintf(stderr, "calibration-rig map: %s\n", model.error().c_str());
    return 1;
  }
  auto poses = io::LoadTrajectory(trajectory_path);
  if (!poses) {
    std::fprintf(stderr, "calibration-rig map: %s\n", poses.error().c_str());
    return 1;
  }
  const mapping::Trajectory trajectory(std::move(*poses));

  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "calibration-rig map: %s: cannot open LCM log\n", log_path.c_str());
    return 1;
  }
  std::error_code ec;
  const auto log_bytes = std::filesystem::file_size(log_path, ec);
  const std::string sonar_channel = ch::Sonar(robot_id), laser_channel = ch::Laser(robot_id);
  std::vector<sensors::SonarScan> sonar;
  std::vector<sensors::LaserScan> laser;
  Counters rejected;
  int64_t events = 0, bytes = 0;
  Progress reading("reading log");
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++events;
    bytes += 28 + static_cast<int64_t>(ev->channel.size()) + ev->datalen;  // event header + payload
    if (log_bytes > 0 && events % 256 == 0) reading.Update(static_cast<double>(bytes) / static_cast<double>(log_bytes));
    if (ev->channel == sonar_channel) {
      sensors::SonarScan scan;
      if (Convert<sonar_scan_t>(*ev, &rejected, &scan)) sonar.push_back(std::move(scan));
    } else if (ev->channel == laser_channel) {
      sensors::LaserScan scan;
      if (Convert<laser_scan_t>(*ev, &rejected, &scan)) laser.push_back(std::move(scan));
    }
  }
  reading.Update(1.0);
  if (sonar.empty()) {
    std::fprintf(stderr, "calibration-rig map: %s: no %s scans among %lld events (rejected: %s)\n", log_path.c_str(),
                 sonar_channel.c_str(), static_cast<long long>(events), rejected.ToString().c_str());
    return 1;
  }

  const double reach = std::max(model->sonar.model.max_range_m, model->laser ? model->laser->model.range_max_m : 0.0) + 0.5;
  const grid::GridGeometry geometry = mapping::CoveringGeometry(trajectory, reach, resolution);
  // The sonar map: `passes` passes, each placing every echo where the previous one's arcs cross.
  auto build_sonar_map = [&](const mapping::SonarMapperOptions& o, const char* what) {
    Progress progress(what);
    return mapping::BuildSonarMap(geometry, *model, o, sonar, trajectory, passes,
                                  [&](double fraction) { progress.Update(fraction); });
  };
  const std::unique_ptr<mapping::SonarMapper> mapper = build_sonar_map(options, "sonar map");
  int failures = 0;
  auto fail = [&](const std::string& what) {
    std::fprintf(stderr, "calibration-rig map: %s\n", what.c_str());
    ++failures;
  };
  // With the laser: the navigation map (laser walls and free space, sonar-only obstacles;
  // its sonar layer has thinner arcs: mapping::NavigationSonarMapperOptions).
  std::optional<mapping::DriveNavigationMap> drive;
  const mapping::NavigationMap* navigation = nullptr;
  if (!laser.empty()) {
    Progress progress("sonar layer");
    auto finished = mapping::MapDriveForNavigation(geometry, *model, sonar, laser, trajectory, passes,
                                                   [&](double fraction) { progress.Update(fraction); });
    if (finished) {
      drive = std::move(*finished);
      navigation = &drive->navigation;
      const auto& n = navigation->stats;
      std::fprintf(stderr,
                   "calibration-rig map: navigation map: %lld laser obstacle cells; sonar obstacle cells: %lld left to "
                   "the laser, %lld where the rig passed, %lld in stray clusters, %lld at %d table tops, %lld kept as "
                   "heard (%lld of them small clusters in a wall's opening: glass across a doorway)\n",
                   static_cast<long long>(n.laser_occupied), static_cast<long long>(n.sonar_explained),
                   static_cast<long long>(n.sonar_swept), static_cast<long long>(n.sonar_dropped),
                   static_cast<long long>(n.sonar_on_tables), n.tables, static_cast<long long>(n.sonar_only),
                   static_cast<long long>(n.sonar_in_openings));
    }
    else fail(finished.error());
  }
  const grid::OccupancyGrid& out_map = navigation ? navigation->map : mapper->map();
  if (const auto saved = io::SaveRosMap(out_map, out_path); !saved) fail(saved.error());
  if (!sonar_out.empty())
    if (const auto saved = io::SaveRosMap(mapper->map(), sonar_out); !saved) fail(saved.error());
  if (drive && !laser_out.empty())
    if (const auto saved = io::SaveRosMap(drive->laser, laser_out); !saved) fail(saved.error());
  if (!laser_out.empty() && laser.empty()) fail("--laser-out: the log has no " + laser_channel + " scans");
  if (!octomap_path.empty())
    if (const auto w = io::WriteBt(io::GridToOcTree(out_map, {}, resolution), octomap_path); !w) fail(w.error());

  const auto& st = mapper->stats();
  // "map" is the map written to --out (the navigation map when the log has laser scans).
  const int64_t occupied = CountState(out_map, grid::CellState::kOccupied);
  const int64_t free_cells = CountState(out_map, grid::CellState::kFree);
  const int64_t sonar_occupied = CountState(mapper->map(), grid::CellState::kOccupied);
  if (!report_path.empty()) {
    std::ofstream out(report_path);
    out << "{\"format_version\": 1, \"command\": \"calibration-rig map\", \"log\": " << JsonString(log_path)
        << ", \"trajectory\": " << JsonString(trajectory_path) << ", \"robot\": " << JsonString(robot_id)
        << ", \"model\": " << JsonString(ResolveModelPath(model_arg)) << ", \"calibration\": " << JsonString(calibration_path) << ", \"poses\": " << trajectory.size()
        << ", \"trajectory_length_m\": " << trajectory.LengthM() << ", \"sonar_scans\": " << sonar.size()
        << ", \"laser_scans\": " << laser.size() << ", \"readings\": " << st.readings << ", \"echoes\": " << st.echoes
        << ", \"no_echo\": " << st.no_echo << ", \"too_close\": " << st.too_close << ", \"no_pose\": " << st.no_pose
        << ", \"unknown_sonar\": " << st.unknown_sonar << ", \"invalid\": " << st.invalid
        << ", \"rejected_messages\": " << rejected.Total() << ", \"passes\": " << passes
        << ", \"arc_cells_dropped\": " << st.arc_cells_dropped << ", \"navigation_map\": " << (navigation ? "true" : "false")
        << ", \"tables\": " << (navigation ? navigation->stats.tables : 0)
        << ", \"map\": {\"path\": " << JsonString(out_path) << ", \"width\": " << geometry.width
        << ", \"height\": " << geometry.height << ", \"resolution_m\": " << geometry.resolution_m
        << ", \"origin\": [" << geometry.origin.x << ", " << geometry.origin.y << "], \"occupied_cells\": " << occupied
        << ", \"free_cells\": " << free_cells << "}, \"sonar_map_occupied_cells\": " << sonar_occupied << "}\n";
    if (!out) fail(report_path + ": cannot write the report");
  }
  std::fprintf(stderr,
               "calibration-rig map: %zu sonar scans (%lld readings: %lld echoes, %lld no echo, %lld without a pose, "
               "%lld unknown sonar, %lld invalid), %zu laser scans, %lld messages rejected (%s); map %d x %d cells at "
               "%.3f m: %lld occupied, %lld free\n",
               sonar.size(), static_cast<long long>(st.readings), static_cast<long long>(st.echoes),
               static_cast<long long>(st.no_echo), static_cast<long long>(st.no_pose),
               static_cast<long long>(st.unknown_sonar), static_cast<long long>(st.invalid), laser.size(),
               static_cast<long long>(rejected.Total()), rejected.ToString().c_str(), geometry.width, geometry.height,
               geometry.resolution_m, static_cast<long long>(occupied), static_cast<long long>(free_cells));
  if (st.no_pose > st.readings / 2)
    std::fprintf(stderr, "calibration-rig map: warning: most readings had no trajectory pose; does the trajectory cover the log's time?\n");
  for (const std::string& p : {out_path, sonar_out, laser_out, octomap_path, report_path})
    if (!p.empty() && std::filesystem::exists(p)) std::printf("wrote: %s\n", p.c_str());
  return failures ? 1 : 0;
}

}  // namespace sonarfleet::rig
