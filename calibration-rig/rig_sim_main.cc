// rig-sim --out DIR [--world NAME|PATH] [--seed S] [--spacing M] [--max-sim-s S]
// The laser reference robot's two drives at deployment, simulated in process and recorded
// as the LCM logs lcm-logger would have written on the rig (scripts/demo's first stage):
//   DIR/calibration.lcmlog  the calibration manoeuvre in the calibration room
//                           (maps/calibration-eval), the robot's TRUE wheels 5 % off and its
//                           8 sonars mounted off their nominal poses (sim::RunCalibrationSim);
//   DIR/survey.lcmlog       a covering drive of the same robot through WORLD (lattice goals
//                           over the free space, sim::RunCoverage);
//   DIR/calibration-start.txt, DIR/survey-start.txt
//                           "x,y,theta_deg": where the rig was put down for each drive (the
//                           known spot that fixes the map frame, `calibration-rig slam --start`).
// NOT the rig's online mode (which is not built yet): both drives are steered on the
// simulator's true pose, standing in for the SLAM pose the rig would steer on. Everything
// after the recording (SLAM, calibration, mapping) reads only the logs, as on the robot.
// ONE JSON object on the last line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "calibration-rig/node/calibration_sim.h"
#include "core/common/flags.h"
#include "sim/engine/coverage_run.h"
#include "sim/engine/world.h"

using namespace sonarfleet;

namespace {

void WriteStart(const std::string& path, const geometry::Pose2& p) {
  std::ofstream out(path);
  out.precision(9);
  out << p.x << "," << p.y << "," << p.theta * 180.0 / M_PI << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Bool("help")) {
    std::printf("usage: rig-sim --out DIR [--world NAME|PATH] [--seed S] [--spacing M] [--max-sim-s S]\n");
    return 0;
  }
  const std::string out_dir = flags.String("out", "");
  const std::string world_name = flags.String("world", "classroom");
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double spacing = flags.Double("spacing", 1.5);
  const double max_sim_s = flags.Double("max-sim-s", 3000.0);
  std::string errors = flags.Errors();
  if (errors.empty() && out_dir.empty()) errors = "--out DIR is required";
  if (errors.empty() && !(spacing >= 0.5 && spacing <= 10.0)) errors = "--spacing must be 0.5..10 m";
  if (errors.empty() && !(max_sim_s > 0)) errors = "--max-sim-s must be positive";
  if (!errors.empty()) {
    std::fprintf(stderr, "rig-sim: %s (--help for usage)\n", errors.c_str());
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "rig-sim: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 1;
  }

  sim::CalibrationSimOptions co;
  co.seed = seed;
  co.progress = true;
  auto cal = sim::RunCalibrationSim(co);
  if (!cal) {
    std::fprintf(stderr, "rig-sim: %s\n", cal.error().c_str());
    return 1;
  }
  if (!cal->manoeuvre_done) {
    std::fprintf(stderr, "rig-sim: the calibration manoeuvre did not finish in %.0f s of sim time\n", cal->sim_s);
    return 1;
  }
  const std::string cal_log = out_dir + "/calibration.lcmlog";
  if (auto w = rig::WriteCalibrationLog(cal_log, *cal); !w) {
    std::fprintf(stderr, "rig-sim: %s\n", w.error().c_str());
    return 1;
  }
  const geometry::Pose2 cal_start = cal->ground_truth.empty() ? cal->robot.start : cal->ground_truth.front().pose;
  const std::string cal_start_path = out_dir + "/calibration-start.txt";
  WriteStart(cal_start_path, cal_start);
  std::fprintf(stderr, "rig-sim: calibration manoeuvre: %.0f s of sim time, %zu laser scans, %zu sonar scans, %d collisions\n",
               cal->sim_s, cal->input.scans.size(), cal->input.sonar.size(), cal->collisions);

  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_name), {sim::DefaultRobotsDir()});
  if (!world) {
    std::fprintf(stderr, "rig-sim: %s\n", world.error().c_str());
    return 1;
  }
  sim::WorldRobot ref = cal->robot;  // the same robot, its true wheels and mounts
  ref.start = world->robots.empty() ? geometry::Pose2() : world->robots[0].start;
  sim::CoverageRunOptions vo;
  vo.seed = seed;
  vo.goal_spacing_m = spacing;
  vo.max_sim_time_s = max_sim_s;
  const sim::CoverageRunResult run = sim::RunCoverage(*world, ref, vo);
  std::vector<sensors::GroundTruth> truth;
  for (const auto& p : run.truth) {
    sensors::GroundTruth g;
    g.utime = p.utime;
    g.pose = p.pose;
    truth.push_back(g);
  }
  const std::string survey_log = out_dir + "/survey.lcmlog";
  if (auto w = rig::WriteRigLog(survey_log, ref.id, {&run.odometry, &run.sonar, &run.laser, &truth}); !w) {
    std::fprintf(stderr, "rig-sim: %s\n", w.error().c_str());
    return 1;
  }
  const std::string start_path = out_dir + "/survey-start.txt";
  WriteStart(start_path, ref.start);
  std::fprintf(stderr, "rig-sim: survey of %s: %.0f m in %.0f s of sim time, %d/%d goals reached, %d collisions\n",
               world_name.c_str(), run.distance_m, run.sim_time_s, run.goals_reached, run.goals, run.collisions);
  std::printf("wrote: %s\nwrote: %s\nwrote: %s\nwrote: %s\n", cal_log.c_str(), cal_start_path.c_str(), survey_log.c_str(),
              start_path.c_str());
  std::printf("{\"robot\": \"%s\", \"calibration_sim_s\": %.1f, \"survey_m\": %.1f, \"survey_sim_s\": %.1f, "
              "\"survey_goals\": %d, \"survey_goals_reached\": %d, \"collisions\": %d}\n",
              ref.id.c_str(), cal->sim_s, run.distance_m, run.sim_time_s, run.goals, run.goals_reached,
              cal->collisions + run.collisions);
  return 0;
}
