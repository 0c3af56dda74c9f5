// carmen2lcm IN OUT.lcmlog [--robot ID] [--virtual-sonar ROBOT.yaml] [--model-laser-offset]
// A CARMEN log (FLASER/ROBOTLASER1/ODOM, plain or .gz) as an LCM log: LASER_<id>,
// ODOM_<id> (raw odometry, resets removed), GROUND_TRUTH_<id> (the logged pose: for the
// corrected logs the SLAM-corrected reference) and, with --virtual-sonar, SONAR_<id>
// derived from each scan. Format and time rules: calibration-rig/node/carmen_import.h.
// Exit 0 done, 1 failed (no output file left), 2 bad usage.
#include <cstdio>

#include "calibration-rig/node/carmen_import.h"
#include "core/common/flags.h"
#include "core/io/robot_model_io.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"model-laser-offset", "help"});
  rig::CarmenImportOptions options;
  options.robot_id = flags.String("robot", options.robot_id);
  const std::string model_path = flags.String("virtual-sonar", "");
  options.model_laser_offset = flags.Bool("model-laser-offset");
  options.virtual_sonar_options.min_cone_coverage =
      flags.Double("min-cone-coverage", options.virtual_sonar_options.min_cone_coverage);
  const bool help = flags.Bool("help");
  const auto& args = flags.positional();
  std::string usage_error = flags.Errors();
  if (usage_error.empty() && !help && args.size() != 2) usage_error = "want IN and OUT.lcmlog";
  if (usage_error.empty() && options.model_laser_offset && model_path.empty())
    usage_error = "--model-laser-offset needs --virtual-sonar ROBOT.yaml";
  if (help || !usage_error.empty()) {
    if (!usage_error.empty()) std::fprintf(stderr, "carmen2lcm: %s\n", usage_error.c_str());
    std::fprintf(help ? stdout : stderr,
                 "usage: carmen2lcm IN OUT.lcmlog [--robot ID] [--virtual-sonar ROBOT.yaml] [--model-laser-offset]\n"
                 "                  [--min-cone-coverage F]\n");
    return help ? 0 : 2;
  }
  if (!model_path.empty()) {
    auto model = io::LoadRobotModel(model_path);
    if (!model) {
      std::fprintf(stderr, "carmen2lcm: %s\n", model.error().c_str());
      return 1;
    }
    options.kinematics = model->kinematics;
    options.virtual_sonar = std::move(*model);
  }
  auto stats = rig::ImportCarmenFile(args[0], options, args[1]);
  if (!stats) {
    std::fprintf(stderr, "carmen2lcm: %s\n", stats.error().c_str());
    return 1;
  }
  std::fprintf(stderr,
               "carmen2lcm: %s -> %s: %lld scans, %lld odometry, %lld sonar scans (readings: %s), "
               "%.1f s%s, %lld times synthesized\n",
               args[0].c_str(), args[1].c_str(), static_cast<long long>(stats->scans),
               static_cast<long long>(stats->odometry), static_cast<long long>(stats->sonar_scans),
               stats->sonar_readings.ToString().c_str(), stats->duration_s,
               stats->coarse_timestamps ? " (coarse timestamps: fixed step)" : "",
               static_cast<long long>(stats->times_synthesized));
  return 0;
}
