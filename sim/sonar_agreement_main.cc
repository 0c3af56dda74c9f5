// sonar-agreement: at seeded random TRUE poses, how the simulator's sonar readings agree
// with the sonar MCL's range table, as the evidence kidnapping detector classes them,
// by what the cone hits (docs/sonar-posts.md). Prints one JSON object keyed by world.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "core/common/flags.h"
#include "core/common/split.h"
#include "sim/engine/sonar_agreement.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"nominal-mounts", "help"});
  if (flags.Bool("help")) {
    std::printf(
        "sonar-agreement [--worlds classroom,willow] [--poses 2000] [--seed 1] [--post-max-m 0.15]\n"
        "                [--near-post-m 0.8] [--patch-m 0.5] [--wrong-mirror X,Y] [--robust-echo-rays K]\n"
        "                [--evidence-fragile-weight W]\n"
        "                [--evidence-fragile-silent S] [--evidence-fragile-longer L] [--nominal-mounts]\n"
        "  --robust-echo-rays: SonarRangeTableOptions::robust_echo_rays; --evidence-fragile-*: MclOptions::evidence_fragile_*\n"
        "  --wrong-mirror X,Y: judge the readings at the pose turned 180 deg about (X, Y), not 1 m off\n");
    return 0;
  }
  const auto worlds = Split(flags.String("worlds", "classroom"));
  sim::SonarAgreementOptions options;
  options.poses = static_cast<int>(flags.Int("poses", options.poses));
  options.seed = static_cast<uint64_t>(flags.Int("seed", static_cast<long long>(options.seed)));
  options.post_max_size_m = flags.Double("post-max-m", options.post_max_size_m);
  options.near_post_m = flags.Double("near-post-m", options.near_post_m);
  options.patch_m = flags.Double("patch-m", options.patch_m);
  const std::vector<std::string> mirror = Split(flags.String("wrong-mirror", ""));
  bool mirror_ok = mirror.empty();
  if (mirror.size() == 2) {
    char *end_x = nullptr, *end_y = nullptr;
    const double mx = std::strtod(mirror[0].c_str(), &end_x), my = std::strtod(mirror[1].c_str(), &end_y);
    mirror_ok = *end_x == '\0' && *end_y == '\0' && std::isfinite(mx) && std::isfinite(my);
    options.wrong_mirror_about = Eigen::Vector2d(mx, my);
  }
  options.filter_uses_truth = !flags.Bool("nominal-mounts");
  localization::SonarRangeTableOptions table_options;
  table_options.robust_echo_rays = static_cast<int>(flags.Int("robust-echo-rays", table_options.robust_echo_rays));
  options.mcl.evidence_fragile_weight = flags.Double("evidence-fragile-weight", options.mcl.evidence_fragile_weight);
  options.mcl.evidence_fragile_silent = flags.Double("evidence-fragile-silent", options.mcl.evidence_fragile_silent);
  options.mcl.evidence_fragile_longer = flags.Double("evidence-fragile-longer", options.mcl.evidence_fragile_longer);
  std::string errors = flags.Errors();
  if (errors.empty() && !(options.poses > 0 && options.poses <= 1000000)) errors = "--poses must be 1..1000000";
  if (errors.empty() && !(options.post_max_size_m >= 0.0 && options.near_post_m >= 0.0 && options.patch_m > 0.0))
    errors = "--post-max-m and --near-post-m must be >= 0, --patch-m > 0";
  if (errors.empty() && !mirror_ok) errors = "--wrong-mirror needs X,Y (two numbers in metres)";
  if (errors.empty() && !(table_options.robust_echo_rays >= 1 && table_options.robust_echo_rays <= 11))
    errors = "--robust-echo-rays must be 1..11";
  if (!errors.empty()) {
    std::fprintf(stderr, "sonar-agreement: %s\n", errors.c_str());
    return 2;
  }
  std::string json = "{";
  for (const std::string& name : worlds) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(name), {sim::DefaultRobotsDir()});
    if (!world) {
      std::fprintf(stderr, "sonar-agreement: %s\n", world.error().c_str());
      return 1;
    }
    if (world->robots.empty()) {
      std::fprintf(stderr, "sonar-agreement: %s: no robots\n", name.c_str());
      return 1;
    }
    // The map the robots localize on in localize-eval: ground truth as a sonar sees it.
    auto table = std::make_shared<const localization::SonarRangeTable>(
        sim::SonarGroundTruthMap(*world), world->robots[0].nominal.sonar.model, table_options);
    const sim::SonarAgreementResult r = sim::MeasureSonarAgreement(*world, table, options);
    json += (json.size() > 1 ? ", \"" : "\"") + name + "\": " + r.Json();
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}
