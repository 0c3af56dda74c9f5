#pragma once
// A second opinion on a converged sonar MCL: is there another place in the map where the
// robot's recent readings fit as well as at the estimate?
//
// A particle filter that has collapsed onto one place cannot tell: the particles that
// would have spoken for a look-alike place (the next aisle between the same desks, the
// same corridor facing the other way) are gone, and the readings fit the wrong place
// well. Absolute fit tests (MclOptions::lost_evidence) suffer from everything the map
// does not show (people, robots, small posts). This audit compares places instead: it
// keeps the readings of the last few metres with their odometry, and scores the whole
// history at every place and heading of the map against the score at the estimate. What
// the map does not show lowers both scores alike.
//
// Search: every table cell where the robot fits (coarse_cell_m) x coarse_heading_bins,
// scored on the readings of the last quick_history_m of travel, the quick_keep best of
// them on the last coarse_history_m; the best of each
// (rival_bucket_m, rival_bucket_rad) bucket is refined by a local search on the whole
// history, as is the estimate. The rival is the best refined place that is not the
// estimate's (farther than rival_min_distance_m or turned more than rival_min_angle_rad).
// Deterministic. Cost: bench/mcl_bench (BM_RivalAudit).
// Pure: poses and readings are arguments.
#include <deque>
#include <optional>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/localization/sonar_likelihood.h"
#include "core/localization/sonar_range_table.h"

namespace sonarfleet::localization {

struct RivalAuditOptions {
  double history_m = 3.0;         // travel (translation + 0.2 m per rad of turning) of readings kept
  double scan_spacing_m = 0.1;    // one kept scan per this much travel
  double quick_history_m = 0.25;  // the global pass scores the readings of this much travel...
  int quick_keep = 4000;          // ...and keeps this many places for...
  double coarse_history_m = 1.0;  // ...the readings of this much travel
  double coarse_cell_m = 0.2;     // global pass position step (a multiple of the table's cell)
  int coarse_heading_bins = 36;   // global pass heading step (10 deg)
  double rival_bucket_m = 0.5;    // one refined candidate per bucket of this size...
  double rival_bucket_rad = 30.0 * M_PI / 180.0;  // ...and heading
  int refine_candidates = 48;     // buckets refined (the best by the global pass)
  // The estimate and the polish_candidates best rivals are judged at their best within
  // this of them (a grid search, then refined): the table's cells and heading bins make
  // the score jump, and the comparison must be fair.
  double polish_m = 0.3;
  double polish_step_m = 0.1;
  double polish_rad = 10.0 * M_PI / 180.0;
  double polish_step_rad = 2.5 * M_PI / 180.0;
  int polish_candidates = 8;
  double rival_min_distance_m = 1.0;  // a rival is a different place: this far...
  double rival_min_angle_rad = 45.0 * M_PI / 180.0;  // ...or turned this much
  // Each window above also reaches back far enough for this many readings (the kept
  // history too). The simulated robots read 4-8 sonars per 5 cm, so their windows hold
  // more and these never bind; the keyframed CARMEN logs give 8 readings per 0.5-0.9 m,
  // and 3 m of them (24 readings) let a look-alike place anywhere in the building tie with
  // the right one: a right filter on ACES waited another minute to be confirmed (localize-real).
  int min_history_readings = 96;
  int min_quick_readings = 8;
  int min_coarse_readings = 32;
};

struct RivalAuditResult {
  bool valid = false;             // false: too little history
  geometry::Pose2 estimate;       // the estimate, refined
  double estimate_log_likelihood = 0.0;
  std::optional<geometry::Pose2> rival;  // the best other place (none: the map has none)
  double rival_log_likelihood = 0.0;
  int readings = 0;               // readings in the history scored
  double history_m = 0.0;         // travel they span
  // Log-likelihood of the rival minus the estimate's (negative: the estimate fits better).
  double margin() const { return rival ? rival_log_likelihood - estimate_log_likelihood : -1e9; }
};

// A sonar's mount on the robot (robot frame), by reading index.
struct AuditMount {
  int index = 0;
  geometry::Pose2 pose;
};

class RivalAudit {
 public:
  RivalAudit(const RivalAuditOptions& options, std::vector<AuditMount> mounts);

  // One filter update's readings, (sonar index, range; negative: no echo), at the odometry
  // pose they were taken at (any fixed frame). Call it every update: the odometry counts the
  // travel; the scan is kept when the robot moved scan_spacing_m since the last kept one.
  void AddScan(const geometry::Pose2& odom_pose, const std::vector<std::pair<int, double>>& readings_m);
  void Clear();
  void SetMounts(std::vector<AuditMount> mounts) { mounts_ = std::move(mounts); }
  double history_m() const;
  int scans() const { return static_cast<int>(scans_.size()); }
  // Travel counted since construction or Clear() (history_m() is the part kept).
  double travel_m() const { return travel_m_; }
  // A copy keeping only the scans of the last span_m of travel.
  RivalAudit Since(double span_m) const;

  // Scores the history at `estimate` (the robot's pose now, in the map) and searches the
  // map for the best other place.
  RivalAuditResult Audit(const geometry::Pose2& estimate, const SonarRangeTable& table,
                         const SonarLikelihood& likelihood) const;

 private:
  struct Ray {
    float x, y, theta;  // sensor pose in the frame of the last kept scan
    int reading_code;   // SonarLikelihood column
  };
  struct Scan {
    geometry::Pose2 odom;
    double travel_m;  // cumulative travel when it was taken
    std::vector<std::pair<int, double>> readings;
  };
  // Rays of the scans taken within `span_m` of travel of the last one, or of as many of the
  // newest scans as hold `min_readings` readings, whichever reaches further back.
  std::vector<Ray> Rays(double span_m, int min_readings, const SonarLikelihood& likelihood) const;
  static double ScoreRays(const std::vector<Ray>& rays, const geometry::Pose2& pose, const SonarRangeTable& table,
                          const SonarLikelihood& likelihood);
  static double ScoreRaysAt(const std::vector<Ray>& rays, const geometry::Pose2& pose, double cos_theta,
                            double sin_theta, const SonarRangeTable& table, const SonarLikelihood& likelihood);
  // A grid search within polish_m / polish_rad, then Refine.
  geometry::Pose2 Polish(const std::vector<Ray>& rays, const geometry::Pose2& around, double* score,
                         const SonarRangeTable& table, const SonarLikelihood& likelihood) const;
  geometry::Pose2 Refine(const std::vector<Ray>& rays, geometry::Pose2 pose, double* score,
                         const SonarRangeTable& table, const SonarLikelihood& likelihood) const;

  RivalAuditOptions options_;
  std::vector<AuditMount> mounts_;
  std::deque<Scan> scans_;
  double travel_m_ = 0.0;
  bool has_last_ = false;
  geometry::Pose2 last_odom_;
};

}  // namespace sonarfleet::localization
