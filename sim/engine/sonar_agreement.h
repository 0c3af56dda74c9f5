#pragma once
// How the sonar MCL's model agrees with the simulator at the TRUE pose (issue 4, the desk
// aisles; docs/sonar-posts.md). For seeded random poses where the robot fits, every sonar's
// simulated reading is compared with the range table's expectation exactly as the
// evidence kidnapping detector sees it (SonarMcl::ConsistencyAt: agree / silent / longer /
// neutral), and tallied by what the simulator's cone hit: a wall, a table top, a post (a
// small obstacle, grid::SmallObstacleMask), only grazing surfaces, or nothing. Pure: no
// clocks, no I/O.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/localization/sonar_mcl.h"
#include "sim/engine/world.h"

namespace sonarfleet::sim {

enum class ConeTarget { kWall, kTableTop, kPost, kGrazing, kNothing };
inline constexpr int kNumConeTargets = 5;
const char* ConeTargetName(ConeTarget target);

struct SonarAgreementOptions {
  int poses = 2000;
  uint64_t seed = 1;
  int robot = 0;                 // whose models (world robot index)
  double post_max_size_m = 0.15;  // what counts as a post (grid::SmallObstacleMask on the world's map)
  double near_post_m = 0.8;       // a pose this close to a post is "in the aisles"
  double patch_m = 0.5;           // the mean evidence is also mapped on patches this wide...
  int patch_min_readings = 200;   // ...that got at least this many readings
  double wrong_offset_m = 1.0;    // the same readings judged at a pose this far off (random direction)...
  // ...or, when set, at the pose turned by 180 deg about this point (a rectangular room's
  // look-alike: the classroom's is its centre, 6, 4).
  std::optional<Eigen::Vector2d> wrong_mirror_about;
  // The filter's mounts: the robot's nominal model (as localize-eval's default) or its true
  // one (a perfect calibration). The simulator always uses the true one.
  bool filter_uses_truth = true;
  localization::MclOptions mcl;  // evidence weights and consistency tolerances
};

// Readings of one kind, by how the detector classes them.
struct AgreementTally {
  int readings = 0, agree = 0, silent = 0, longer = 0, neutral = 0;
  double evidence = 0.0;      // sum of the per-reading log-likelihood ratios
  double longer_by_m = 0.0;   // sum of (measured - expected) over the longer ones
  void Add(const AgreementTally& o);
  double EvidencePerReading() const { return readings ? evidence / readings : 0.0; }
  std::string Json() const;  // {"readings":...,"agree":share,...,"evidence_per_reading":...}
};

struct SonarAgreementResult {
  int poses = 0, poses_near_posts = 0;
  AgreementTally all, near_posts, away_from_posts;
  std::array<AgreementTally, kNumConeTargets> by_target{};  // by the simulator's cone (ConeTarget)
  // Readings whose cone holds a post anywhere (facing or not, nearest or not).
  AgreementTally cone_holds_post;
  // The same readings at a wrong pose (wrong_offset_m away, where the robot fits): what the
  // detector must still tell apart.
  AgreementTally wrong_place;
  // Readings whose expected echo is fragile (SonarRangeTable::Fragile), at the true and the wrong pose.
  AgreementTally fragile, wrong_place_fragile;
  // Patches of patch_m with enough readings, how many have a mean evidence >= 0 (the CUSUM
  // would drift up there at the true pose), and the worst one.
  int patches = 0, patches_not_negative = 0;
  double worst_patch_evidence = 0.0, worst_patch_x = 0.0, worst_patch_y = 0.0;
  std::string Json() const;
};

// `table` must be built from the map the filter localizes on (e.g. SonarGroundTruthMap).
SonarAgreementResult MeasureSonarAgreement(const World& world,
                                           std::shared_ptr<const localization::SonarRangeTable> table,
                                           const SonarAgreementOptions& options);

}  // namespace sonarfleet::sim
