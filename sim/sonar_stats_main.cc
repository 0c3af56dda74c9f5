// sonar-stats --real FILE [--world NAME] [--room WxH] [--seconds S] [--seed S] [--robot YAML]
// Compares our sonar model with real sonar readings: the statistics of the UCI
// wall-following recording (a SCITOS G5's 24-sonar ring, Freire, Veloso & Barreto 2009,
// CC BY 4.0) next to the same statistics of a simulated SCITOS-G5-like robot following
// a wall with the default robot's sonar model (config/robots/default.yaml; --robot
// takes another robot file's sonar model, for what-if runs). Prints a
// table to stderr and, as the last stdout line, one JSON object.
//
// Sensor geometry: the UCI table gives sensor k the reference angle (k - 13) * 15 deg
// (US13 = 0, US14 = 15, US19 = 90, US1 = 180, US2 = -165 deg). The readings show that
// 0 deg is the direction of travel and angles grow counter-clockwise: during
// Move-Forward US13 shortens and US1 lengthens by ~0.15 m/s, and during
// Sharp-Right-Turn features move to higher indices by ~1 sensor (15 deg) per second.
// So mount k sits at bearing (k - 13) * 15 deg, counter-clockwise from the robot's x axis.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/common/flags.h"
#include "core/grid/distance_field.h"
#include "core/io/robot_model_io.h"
#include "core/io/uci_sonar_io.h"
#include "core/sensors/sonar_statistics.h"
#include "sim/engine/fleet_simulator.h"

using namespace sonarfleet;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kUciRateHz = 9.0;     // UCI description: 9 samples per second
constexpr double kRingRadiusM = 0.27;  // SCITOS G5 sonar ring
constexpr double kBodyRadiusM = 0.29;  // footprint for collisions
constexpr double kMaxRangeM = io::kUciNoEchoRangeM;
constexpr int kFrontSensor = 12;  // 0-based index of US13

double BearingOf(int k) { return (k - kFrontSensor) * 15.0 * kDeg; }

// A SCITOS-G5-like robot: the default robot's sonar model with a 5 m range on 24
// sensors that fire together at the recording's sample rate.
robot::RobotModel ScitosLikeModel(const robot::RobotModel& base) {
  robot::RobotModel m = base;
  m.name = "scitos-g5-like";
  m.radius_m = kBodyRadiusM;
  m.sonar.model.max_range_m = kMaxRangeM;
  m.sonar.group_period_s = 1.0 / kUciRateHz;  // one group: every sonar at 9 Hz
  m.sonar.mounts.clear();
  for (int k = 0; k < io::kUciNumSonars; ++k) {
    const double b = BearingOf(k);
    m.sonar.mounts.push_back(
        {k, geometry::Pose2(kRingRadiusM * std::cos(b), kRingRadiusM * std::sin(b), b), 0});
  }
  m.laser.reset();
  return m;
}

// An empty rectangular room, interior [0, w] x [0, h], walls 0.25 m thick.
grid::OccupancyGrid RectangularRoom(double w_m, double h_m) {
  grid::GridGeometry g;
  g.resolution_m = 0.05;
  const double wall = 0.25;
  g.origin = geometry::Pose2(-wall, -wall, 0.0);
  g.width = static_cast<int>(std::lround((w_m + 2 * wall) / g.resolution_m));
  g.height = static_cast<int>(std::lround((h_m + 2 * wall) / g.resolution_m));
  grid::OccupancyGrid grid(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const Eigen::Vector2d c = g.CellCenter(cx, cy);
      const bool inside = c.x() > 0 && c.x() < w_m && c.y() > 0 && c.y() < h_m;
      grid.SetProbability(cx, cy, inside ? 0.01 : 0.99);
    }
  return grid;
}

struct WallFollowerOptions {
  double cruise_v_mps = 0.15;      // the recording's forward speed (see the header comment)
  double turn_omega_radps = 0.17;  // its sharp turns: ~0.64 sensors (10 deg) per second
  double target_m = 0.6;           // left sonar range to keep (real left ranges: 0.4-0.8 m)
  double front_turn_m = 0.75;      // front echo closer than this: turn right in place
  double front_clear_m = 0.9;      // ... until it is farther than this
  double diagonal_turn_m = 0.45;   // the same for the +-30 deg sensors
  double lost_wall_m = 1.3;        // no left echo closer: arc left to find the wall
  double kp_radps_per_m = 0.6;     // lateral error gain
  double ka_radps_per_m = 0.8;     // wall-angle gain on r(120 deg) - r(60 deg)
  double max_omega_radps = 0.4;
};

// Follows the wall on its left (clockwise round a room, as in the recording) on its
// own sonars: turn right in place at a wall ahead, arc left when the wall is lost,
// otherwise a PD law on the left range (D from the angle between the 60 and 120 deg
// readings: heading toward the wall shortens the 60 deg one). When the odometry says
// the wheels stopped although it drives (a bumper hit in clutter), it backs up.
class WallFollower {
 public:
  explicit WallFollower(const WallFollowerOptions& o) : o_(o) {}

  void OnOdometry(double v_mps, int64_t utime) {
    if (v_mps > 0.2 * o_.cruise_v_mps || last_.v_mps <= 0.0) moving_utime_ = utime;
  }

  // `r`: the latest scan; a too-close reading counts as an echo at the minimum range.
  kinematics::Twist Command(const std::vector<sensors::RangeSample>& r, int64_t utime) {
    last_ = Decide(r, utime);
    return last_;
  }

 private:
  kinematics::Twist Decide(const std::vector<sensors::RangeSample>& r, int64_t utime) {
    if (utime - moving_utime_ > kStuckUs) backup_until_utime_ = utime + kBackupUs;
    if (utime < backup_until_utime_) {
      moving_utime_ = utime;
      return {-0.5 * o_.cruise_v_mps, -o_.turn_omega_radps};
    }
    auto at = [&](int bearing_deg) { return r[(kFrontSensor + bearing_deg / 15 + 24) % 24]; };
    auto range = [&](int bearing_deg) {
      return at(bearing_deg).echo ? at(bearing_deg).range_m : std::numeric_limits<double>::infinity();
    };
    const double front = std::min({range(0), range(15), range(-15)});
    const double diagonal = std::min(range(30), range(-30));
    const double left = std::min({range(75), range(90), range(105)});
    if (turning_ ? front < o_.front_clear_m : (front < o_.front_turn_m || diagonal < o_.diagonal_turn_m)) {
      turning_ = true;
      return {0.0, -o_.turn_omega_radps};
    }
    turning_ = false;
    if (!(left < o_.lost_wall_m)) {
      // Never saw a wall: drive straight until one is ahead. Lost it: go round the corner.
      return seen_wall_ ? kinematics::Twist{o_.cruise_v_mps, o_.cruise_v_mps / (o_.target_m + kRingRadiusM)}
                        : kinematics::Twist{o_.cruise_v_mps, 0.0};
    }
    seen_wall_ = true;
    double omega = o_.kp_radps_per_m * (left - o_.target_m);
    if (at(60).echo && at(120).echo) omega -= o_.ka_radps_per_m * (at(120).range_m - at(60).range_m);
    omega = std::clamp(omega, -o_.max_omega_radps, o_.max_omega_radps);
    return {o_.cruise_v_mps, omega};
  }

  static constexpr int64_t kStuckUs = 1'500'000;
  static constexpr int64_t kBackupUs = 1'500'000;
  WallFollowerOptions o_;
  bool turning_ = false;
  bool seen_wall_ = false;
  kinematics::Twist last_;
  int64_t moving_utime_ = 0;
  int64_t backup_until_utime_ = -1;
};

struct SimRun {
  sensors::RingSequence frames;
  double seconds = 0.0;
  double distance_m = 0.0;
  double laps = 0.0;  // clockwise turns of the heading
  int collisions = 0;
  double wall_distance_median_m = 0.0;  // true distance from the ring to the nearest wall
  double forward_fraction = 0.0;        // share of commands that drive (not turn in place)
  geometry::Pose2 end_pose;
};

SimRun Simulate(sim::World world, double seconds, uint64_t seed) {
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  const grid::DistanceField field(world.map, df);
  const double surface = 0.5 * world.map.geometry().resolution_m;
  sim::FleetSimulatorOptions options;
  options.seed = seed;
  sim::FleetSimulator sim(std::move(world), options);
  WallFollower follower({});
  SimRun run;
  sim::StepOutput out;
  std::vector<double> wall_distances;
  double last_theta = sim.state(0).pose.theta, heading_change = 0.0;
  int commands = 0, driving = 0;
  const int64_t end_utime = sim.utime() + static_cast<int64_t>(std::llround(seconds * 1e6));
  sim.SetCommand(0, {});
  while (sim.utime() < end_utime) {
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      if (e.type == sim::SimEvent::Type::kCollisionWall) ++run.collisions;
    for (const auto& [i, gt] : out.ground_truth) {
      heading_change += geometry::NormalizeAngle(gt.pose.theta - last_theta);
      last_theta = gt.pose.theta;
    }
    for (const auto& [i, odo] : out.odometry) follower.OnOdometry(odo.v_mps, odo.utime);
    for (const auto& [i, scan] : out.sonar) {
      std::vector<sensors::RangeSample> frame(io::kUciNumSonars), seen(io::kUciNumSonars);
      for (const auto& m : scan.readings) {
        frame[m.index] = {m.range_m, m.status == sensors::SonarStatus::kValid};
        seen[m.index] = {m.range_m, m.status != sensors::SonarStatus::kNoEcho};
      }
      const kinematics::Twist cmd = follower.Command(seen, scan.utime);
      sim.SetCommand(0, cmd);
      ++commands;
      driving += cmd.v_mps > 0.0;
      run.frames.push_back(std::move(frame));
      wall_distances.push_back(field.At(sim.state(0).pose.translation()) - surface - kRingRadiusM);
    }
  }
  run.seconds = seconds;
  run.end_pose = sim.state(0).pose;
  run.distance_m = sim.state(0).distance_travelled_m;
  run.laps = -heading_change / (2.0 * M_PI);
  run.wall_distance_median_m = sensors::Percentile(wall_distances, 0.5);
  run.forward_fraction = commands > 0 ? static_cast<double>(driving) / commands : 0.0;
  return run;
}

std::string HistogramKey(const std::vector<double>& edges, size_t bin) {
  auto num = [](double v) {
    char b[16];
    std::snprintf(b, sizeof(b), "%g", v);
    return std::string(b);
  };
  const std::string lo = bin == 0 ? "0" : num(edges[bin - 1]);
  const std::string hi = bin < edges.size() ? num(edges[bin]) : num(kMaxRangeM);
  return lo + "-" + hi + "_m";
}

// What the recording says about its own geometry, from the readings alone (no pose is
// recorded): the room's size, the lap period, and which way the ring is numbered.
struct RealGeometry {
  double chord_p25_m = 0.0;  // opposite sensors' ranges + ring diameter: a chord through the robot
  double chord_p75_m = 0.0;
  int lap_rows = 0;                    // lag at which the readings repeat best
  double us13_rate_forward_mps = 0.0;  // median d(range)/dt during Move-Forward
  double us1_rate_forward_mps = 0.0;
  double sharp_right_shift_per_s = 0.0;  // mean index shift of the ring's pattern per second
};

RealGeometry AnalyseRealGeometry(const std::vector<io::UciSonarRow>& rows) {
  RealGeometry g;
  const int n = static_cast<int>(rows.size());
  const int per_s = static_cast<int>(kUciRateHz);
  auto clamped = [&](int t, int k) { return std::min(rows[t].range_m[(k + 24) % 24], kMaxRangeM); };
  std::vector<double> chords;
  for (const auto& r : rows)
    for (int k = 0; k < 12; ++k)
      if (r.range_m[k] < kMaxRangeM && r.range_m[k + 12] < kMaxRangeM)
        chords.push_back(r.range_m[k] + r.range_m[k + 12] + 2 * kRingRadiusM);
  g.chord_p25_m = sensors::Percentile(chords, 0.25);
  g.chord_p75_m = sensors::Percentile(chords, 0.75);
  double best = std::numeric_limits<double>::infinity();
  for (int lag = 300; lag <= 2000 && lag < n; lag += 10) {
    double sum = 0.0;
    int count = 0;
    for (int t = 0; t + lag < n; t += 7, ++count)
      for (int k = 0; k < 24; ++k) sum += std::abs(clamped(t, k) - clamped(t + lag, k));
    if (count > 0 && sum / count < best) best = sum / count, g.lap_rows = lag;
  }
  auto all = [&](int t, io::UciMotion m) {
    for (int u = t; u <= t + per_s; ++u)
      if (rows[u].motion != m) return false;
    return true;
  };
  std::vector<double> us13, us1;
  double shift_sum = 0.0;
  int shifts = 0;
  for (int t = 0; t + per_s < n; ++t) {
    if (all(t, io::UciMotion::kMoveForward)) {
      for (auto [k, out] : {std::pair{kFrontSensor, &us13}, std::pair{0, &us1}})
        if (rows[t].range_m[k] < 2.5 && rows[t + per_s].range_m[k] < 2.5)
          out->push_back(rows[t + per_s].range_m[k] - rows[t].range_m[k]);
    }
    if (all(t, io::UciMotion::kSharpRightTurn)) {
      // The shift that best maps the ring's pattern at t onto the one a second later.
      int best_shift = 0;
      double best_cost = std::numeric_limits<double>::infinity();
      for (int shift = -4; shift <= 4; ++shift) {
        double cost = 0.0;
        for (int k = 0; k < 24; ++k) cost += std::abs(clamped(t, k) - clamped(t + per_s, k + shift));
        if (cost < best_cost) best_cost = cost, best_shift = shift;
      }
      shift_sum += best_shift;
      ++shifts;
    }
  }
  const double seconds = per_s / kUciRateHz;
  g.us13_rate_forward_mps = sensors::Percentile(us13, 0.5) / seconds;
  g.us1_rate_forward_mps = sensors::Percentile(us1, 0.5) / seconds;
  g.sharp_right_shift_per_s = shifts > 0 ? shift_sum / shifts / seconds : 0.0;
  return g;
}

std::string StatsJson(const sensors::SonarStatistics& s) {
  std::string j = "{";
  char b[256];
  std::snprintf(b, sizeof(b), "\"readings\": %lld, \"no_echo_rate\": %.4f, \"range_hist\": {",
                static_cast<long long>(s.readings), s.no_echo_rate);
  j += b;
  for (size_t i = 0; i < s.range_hist.size(); ++i) {
    std::snprintf(b, sizeof(b), "%s\"%s\": %.4f", i ? ", " : "", HistogramKey(s.histogram_edges_m, i).c_str(),
                  s.range_hist[i]);
    j += b;
  }
  std::snprintf(b, sizeof(b),
                "}, \"step_abs_median_m\": %.4f, \"step_abs_p90_m\": %.4f, \"spike_rate\": %.5f, \"spikes\": "
                "%lld, \"spikes_long\": %lld, "
                "\"isolated_no_echo_rate\": %.4f, \"step_abs_median_by_range_m\": {",
                s.step_abs_median_m, s.step_abs_p90_m, s.spike_rate, static_cast<long long>(s.spikes),
                static_cast<long long>(s.spikes_long), s.isolated_no_echo_rate);
  j += b;
  for (size_t i = 0; i < s.step_abs_median_by_range_m.size(); ++i) {
    std::snprintf(b, sizeof(b), "%s\"%s\": %.4f", i ? ", " : "", HistogramKey(s.histogram_edges_m, i).c_str(),
                  s.step_abs_median_by_range_m[i]);
    j += b;
  }
  std::snprintf(b, sizeof(b), "}, \"second_diff_abs_median_m\": %.4f, \"noise_std_est_by_range_m\": {",
                s.second_diff_abs_median_m);
  j += b;
  for (size_t i = 0; i < s.second_diff_abs_median_by_range_m.size(); ++i) {
    std::snprintf(b, sizeof(b), "%s\"%s\": %.4f", i ? ", " : "", HistogramKey(s.histogram_edges_m, i).c_str(),
                  sensors::WhiteNoiseStdFromSecondDifference(s.second_diff_abs_median_by_range_m[i]));
    j += b;
  }
  std::snprintf(b, sizeof(b), "}, \"isolated_no_echo_rate_by_range\": {");
  j += b;
  for (size_t i = 0; i < s.isolated_no_echo_rate_by_range.size(); ++i) {
    std::snprintf(b, sizeof(b), "%s\"%s\": %.4f", i ? ", " : "", HistogramKey(s.histogram_edges_m, i).c_str(),
                  s.isolated_no_echo_rate_by_range[i]);
    j += b;
  }
  j += "}, \"no_echo_rate_per_sensor\": [";
  for (size_t k = 0; k < s.no_echo_rate_per_sensor.size(); ++k) {
    std::snprintf(b, sizeof(b), "%s%.3f", k ? ", " : "", s.no_echo_rate_per_sensor[k]);
    j += b;
  }
  return j + "]}";
}

void PrintTable(const sensors::SonarStatistics& real, const sensors::SonarStatistics& sim) {
  std::fprintf(stderr, "\n%-34s %12s %12s\n", "statistic", "real (UCI)", "sim");
  auto row = [](const char* name, double a, double b, const char* fmt) {
    char line[128];
    std::snprintf(line, sizeof(line), "%%-34s %s %s\n", fmt, fmt);
    std::fprintf(stderr, line, name, a, b);
  };
  row("readings", static_cast<double>(real.readings), static_cast<double>(sim.readings), "%12.0f");
  row("no-echo rate", real.no_echo_rate, sim.no_echo_rate, "%12.4f");
  for (size_t i = 0; i < real.range_hist.size(); ++i) {
    const std::string name = "valid in " + HistogramKey(real.histogram_edges_m, i);
    row(name.c_str(), real.range_hist[i], sim.range_hist[i], "%12.4f");
  }
  row("|step| median (m)", real.step_abs_median_m, sim.step_abs_median_m, "%12.4f");
  row("|step| p90 (m)", real.step_abs_p90_m, sim.step_abs_p90_m, "%12.4f");
  for (size_t i = 0; i < real.step_abs_median_by_range_m.size(); ++i) {
    const std::string name = "|step| median from " + HistogramKey(real.histogram_edges_m, i);
    row(name.c_str(), real.step_abs_median_by_range_m[i], sim.step_abs_median_by_range_m[i], "%12.4f");
  }
  row("|2nd difference| median (m)", real.second_diff_abs_median_m, sim.second_diff_abs_median_m, "%12.4f");
  for (size_t i = 0; i < real.second_diff_abs_median_by_range_m.size(); ++i) {
    const std::string name = "noise std est. at " + HistogramKey(real.histogram_edges_m, i);
    row(name.c_str(), sensors::WhiteNoiseStdFromSecondDifference(real.second_diff_abs_median_by_range_m[i]),
        sensors::WhiteNoiseStdFromSecondDifference(sim.second_diff_abs_median_by_range_m[i]), "%12.4f");
  }
  row("spike rate", real.spike_rate, sim.spike_rate, "%12.5f");
  row("  spikes longer than neighbours", static_cast<double>(real.spikes_long),
      static_cast<double>(sim.spikes_long), "%12.0f");
  row("  spikes shorter than neighbours", static_cast<double>(real.spikes - real.spikes_long),
      static_cast<double>(sim.spikes - sim.spikes_long), "%12.0f");
  row("isolated no-echo rate (dropouts)", real.isolated_no_echo_rate, sim.isolated_no_echo_rate, "%12.4f");
  for (size_t i = 0; i < real.isolated_no_echo_rate_by_range.size(); ++i) {
    const std::string name = "  dropouts near " + HistogramKey(real.histogram_edges_m, i);
    row(name.c_str(), real.isolated_no_echo_rate_by_range[i], sim.isolated_no_echo_rate_by_range[i],
        "%12.4f");
  }
  std::fprintf(stderr, "\nno-echo rate per sensor (bearing: 0 = direction of travel, + = left)\n");
  std::fprintf(stderr, "%-6s %8s %8s %8s\n", "sensor", "bearing", "real", "sim");
  for (int k = 0; k < real.num_sensors; ++k)
    std::fprintf(stderr, "S%-5d %8.0f %8.3f %8.3f\n", k + 1, geometry::NormalizeAngle(BearingOf(k)) / kDeg,
                 real.no_echo_rate_per_sensor[k], k < sim.num_sensors ? sim.no_echo_rate_per_sensor[k] : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Has("help")) {
    std::printf(
        "usage: sonar-stats --real FILE [--world NAME] [--room WxH] [--seconds S] [--seed S] [--robot "
        "YAML]\n");
    return 0;
  }
  const std::string real_path = flags.String("real", "");
  const std::string world_name = flags.String("world", "");
  // The recording's room, from its own readings: opposite-sensor chords through the robot
  // have quartiles 2.91 / 4.24 m (AnalyseRealGeometry). An empty rectangle is simpler than
  // the classroom (whose desks make geometric spikes) and sized like the real room.
  const std::string room = flags.String("room", "4.3x2.8");
  // Default: as long as the recording (5456 rows at 9 Hz).
  const double seconds = flags.Double("seconds", 5456.0 / kUciRateHz);
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const std::string robots_dir = sim::DefaultRobotsDir();
  const std::string robot_yaml = flags.String("robot", robots_dir + "/default.yaml");
  double room_w = 0.0, room_h = 0.0;
  const bool room_ok =
      std::sscanf(room.c_str(), "%lfx%lf", &room_w, &room_h) == 2 && room_w > 2.0 && room_h > 2.0;
  if (const std::string e = flags.Errors(); !e.empty() || real_path.empty() || !room_ok || !(seconds > 0)) {
    std::fprintf(stderr, "sonar-stats: %s\n",
                 !e.empty()          ? e.c_str()
                 : real_path.empty() ? "--real FILE is required"
                 : !room_ok          ? "--room must be WxH in metres, both above 2 (e.g. 4.3x2.8)"
                                     : "--seconds must be positive");
    return 2;
  }

  const auto rows = io::ParseUciSonarCsv(real_path);
  if (!rows) {
    std::fprintf(stderr, "sonar-stats: %s\n", rows.error().c_str());
    return 1;
  }
  sensors::RingSequence real_frames;
  for (const io::UciSonarRow& r : *rows) {
    std::vector<sensors::RangeSample> f;
    for (double v : r.range_m)
      f.push_back({v, v < io::kUciNoEchoRangeM});  // 5.000 (and the few above): no echo
    real_frames.push_back(std::move(f));
  }

  const auto base = io::LoadRobotModel(robot_yaml);
  if (!base) {
    std::fprintf(stderr, "sonar-stats: %s\n", base.error().c_str());
    return 1;
  }
  sim::WorldRobot robot;
  robot.id = "scitos";
  robot.model_name = "default";
  robot.nominal = robot.truth = ScitosLikeModel(*base);
  sim::World world;
  std::string world_desc;
  if (world_name.empty()) {
    world.name = "uci-like-room";
    world.map = RectangularRoom(room_w, room_h);
    // Along the north wall heading east, the wall on the left: clockwise laps.
    robot.start = geometry::Pose2(0.5 * room_w, room_h - 0.6 - kRingRadiusM, 0.0);
    char b[96];
    std::snprintf(b, sizeof(b), "empty %.2f x %.2f m room", room_w, room_h);
    world_desc = b;
  } else {
    auto loaded = sim::LoadWorld(sim::ResolveWorldPath(world_name), {robots_dir});
    if (!loaded) {
      std::fprintf(stderr, "sonar-stats: %s\n", loaded.error().c_str());
      return 1;
    }
    world = std::move(*loaded);
    robot.start = world.robots.front().start;  // only this robot: the others would be obstacles
    world_desc = "world " + world.name;
  }
  world.robots = {robot};

  const RealGeometry geo = AnalyseRealGeometry(*rows);
  std::fprintf(stderr,
               "real geometry: opposite-sensor chords p25 %.2f m, p75 %.2f m; readings repeat every %d rows "
               "(%.0f s); during Move-Forward US13 changes %+.3f m/s and US1 %+.3f m/s; during "
               "Sharp-Right-Turn the ring pattern shifts %+.2f sensors/s\n",
               geo.chord_p25_m, geo.chord_p75_m, geo.lap_rows, geo.lap_rows / kUciRateHz,
               geo.us13_rate_forward_mps, geo.us1_rate_forward_mps, geo.sharp_right_shift_per_s);
  const SimRun run = Simulate(std::move(world), seconds, seed);
  const sensors::SonarStatistics real = sensors::ComputeSonarStatistics(real_frames);
  const sensors::SonarStatistics simulated = sensors::ComputeSonarStatistics(run.frames);

  const auto& o = robot.truth.sonar.model;
  std::fprintf(
      stderr,
      "sonar-stats: real %s: %zu rows. sim: %s, %.0f s, %zu scans at %.0f Hz, %.1f m, %.2f clockwise laps, "
      "%d wall collisions, median ring-to-wall %.2f m, driving %.0f%% of the time, end pose (%.2f, %.2f, "
      "%.0f deg)\n",
      real_path.c_str(), rows->size(), world_desc.c_str(), run.seconds, run.frames.size(), kUciRateHz,
      run.distance_m, run.laps, run.collisions, run.wall_distance_median_m, 100.0 * run.forward_fraction,
      run.end_pose.x, run.end_pose.y, run.end_pose.theta / kDeg);
  std::fprintf(stderr,
               "sim sonar model (%s, max range %.1f m): half-angle %.0f deg, critical angle "
               "%.0f deg, noise %.3f m + %.3f/m, dropout %.3f, late echo %.2f (x1.1-%.1f)\n",
               robot_yaml.c_str(), o.max_range_m, o.half_angle_rad / kDeg, o.critical_angle_rad / kDeg,
               o.range_noise_std_m, o.range_noise_std_per_m, o.dropout_probability, o.late_echo_probability,
               1.0 + o.late_echo_max_extra_fraction);
  PrintTable(real, simulated);

  char notes[1280];
  std::snprintf(
      notes, sizeof(notes),
      "real: UCI wall-following SCITOS G5 (Freire, Veloso, Barreto 2009, CC BY 4.0), ranges >= 5 m = no "
      "echo. sim: %s sonar model with max range 5 m on 24 sonars at radius %.2f m, bearing "
      "(k-13)*15 deg (US13 ahead, counter-clockwise), %g Hz, wall-following (left wall, %.2f m/s) in %s "
      "for %.0f s, seed %llu: %.1f laps, %d collisions, median ring-to-wall %.2f m. range_hist = fractions "
      "of valid readings; steps between consecutive valid samples of one sensor; spike = >0.5 m from both "
      "neighbours that agree within 0.1 m",
      robot_yaml.substr(robot_yaml.find_last_of('/') + 1).c_str(), kRingRadiusM, kUciRateHz,
      WallFollowerOptions{}.cruise_v_mps, world_desc.c_str(), run.seconds,
      static_cast<unsigned long long>(seed), run.laps, run.collisions, run.wall_distance_median_m);
  char geo_json[512];
  std::snprintf(geo_json, sizeof(geo_json),
                "{\"chord_p25_m\": %.3f, \"chord_p75_m\": %.3f, \"lap_rows\": %d, \"us13_rate_forward_mps\": "
                "%.3f, \"us1_rate_forward_mps\": %.3f, \"sharp_right_shift_sensors_per_s\": %.3f}",
                geo.chord_p25_m, geo.chord_p75_m, geo.lap_rows, geo.us13_rate_forward_mps,
                geo.us1_rate_forward_mps, geo.sharp_right_shift_per_s);
  char run_json[512];
  std::snprintf(
      run_json, sizeof(run_json),
      "{\"seconds\": %.1f, \"scans\": %zu, \"distance_m\": %.1f, \"laps\": %.2f, \"collisions\": %d, "
      "\"ring_to_wall_median_m\": %.3f, \"driving_fraction\": %.3f}",
      run.seconds, run.frames.size(), run.distance_m, run.laps, run.collisions, run.wall_distance_median_m,
      run.forward_fraction);
  std::printf("{\"real\": %s, \"sim\": %s, \"real_geometry\": %s, \"sim_run\": %s, \"notes\": \"%s\"}\n",
              StatsJson(real).c_str(), StatsJson(simulated).c_str(), geo_json, run_json, notes);
  return 0;
}
