#pragma once
// SonarMcl fed by a robot's raw data streams: odometry (dead-reckoned poses) and sonar
// scans, with the update policy of AMCL (update after enough motion, or after a while
// standing still), and the rival audit (rival_audit.h) that confirms a localization.
// Shared by fleet-agent, its offline replay and the simulation experiments, so they all
// localize the same way.
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "core/localization/rival_audit.h"
#include "core/localization/sonar_mcl.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::localization {

struct SonarLocalizerOptions {
  double update_min_travel_m = 0.05;  // update after this much motion...
  double update_min_rotation_rad = 0.05;
  double update_max_interval_s = 0.5;  // ...or this much time
  // A localized filter, not in doubt, whose robot moved less than this since the last update
  // (travel plus 0.2 m per rad) only measures the readings (SonarMcl::Correct hold_belief): no motion
  // noise, no reweighing, no resampling, and the odometry step is kept for the next update.
  // Updating on them, an idle fleet robot's right estimate crept 1.4 m along the classroom's
  // corridor in 80 s while robots drove past it. <= 0: every update weighs.
  double hold_below_travel_m = 0.01;
  // ...and only while the update's readings do not say the estimate is the wrong place
  // (ReadingAgreement::evidence <= 0): a robot picked up while it stands is weighed at once.
  bool hold_only_while_fitting = true;
  MclOptions mcl;
  // While the filter is localized, its random particles are drawn near the estimate with
  // these standard deviations (they become mcl.localized_injection_std_*; without the audit
  // they are drawn uniformly, always). The whole map is searched by the rival audit, which
  // must win over metres of readings, not by random particles that one surprising update may
  // favour: in classroom seed 9 of localize-track a right filter went lost at a desk's end
  // when injected particles on the half-turn twin took half the weight. RMSE over 30 m of
  // tracking, classroom / office: 1.0 / 2.1 m with uniform injection, 0.21 / 0.065 m with
  // these. While the suspicion is up (below) they are drawn uniformly again: without that,
  // the office's false confidence after kidnappings went 1.7 -> 2.9 %.
  double near_injection_std_xy_m = 0.3;
  double near_injection_std_theta_rad = 0.3;
  // The rival audit: when the filter becomes localized, the readings of the last
  // audit.history_m must fit the estimate better than any other place of the map by
  // confirm_margin (log-likelihood); else the filter is not localized yet and that place
  // gets particles. While localized, every audit_period_m of travel, a place that fits
  // better than the estimate by switch_margin gets particles and the localization is to be
  // confirmed again. Off: audit = false.
  bool audit = true;
  RivalAuditOptions audit_options;
  double audit_confirm_margin = 10.0;
  double audit_switch_margin = 20.0;
  // A rival winning a periodic audit by less than audit_second_opinion_below gets particles
  // only if it also wins a second opinion: such a win can be chance (a twin corridor, the
  // room's half-turn twin), and particles at a twin can carry a right filter off (a
  // kidnapping wins by hundreds). The second opinion is an audit of the readings since the
  // first began, once they span audit_second_opinion_m, with the suspicion's margin; it must
  // name the same place. In doubt until then. <= audit_switch_margin: particles at once.
  double audit_second_opinion_below = 60.0;
  double audit_second_opinion_m = 1.0;
  // A doubt (suspicion or second opinion) whose audit has not started this long (sensor
  // time) after it was raised, for lack of motion, is dropped: as MCL says. <= 0: never.
  double audit_doubt_timeout_s = 5.0;
  double audit_period_m = 3.0;
  double audit_min_history_m = 1.5;
  int audit_hypothesis_particles = 2000;
  // An audit takes a few hundred filter updates' time (bench/mcl_bench BM_RivalAudit), so
  // it runs on a worker thread, on a copy of the history, while the filter goes on. Its
  // verdict is applied at the first update at least audit_delay_s (sensor time) after it
  // started, waiting for the worker if it is not done: the same data give the same
  // verdicts at the same updates, however fast the computer. Meanwhile a localization to
  // be confirmed is reported as converging. 0: the audit runs inside the update.
  double audit_delay_s = 1.0;
  // Suspicion (a kidnapping): while localized, a CUSUM of the readings' evidence against
  // the estimate (MclEstimate::evidence: longer and silent readings count, shorter ones do
  // not) that crosses audit_suspicion_evidence starts an audit of the readings since the
  // sum was last zero (where the misfit began), once they span audit_suspicion_min_m. A
  // place that fits them better than the estimate by audit_suspicion_margin gets particles,
  // the localization is to be confirmed again and the readings before the misfit are
  // dropped. The audit judges, so a passing crowd only costs an audit. <= 0: off.
  double audit_suspicion_evidence = 5.0;
  double audit_suspicion_min_m = 0.5;
  double audit_suspicion_margin = 15.0;
  // From the crossing until its audit's verdict, the localization is in doubt and reported
  // as converging (a kidnapped robot stops claiming its old place at once); a verdict for
  // the estimate makes it localized again. false: reported as localized meanwhile.
  bool audit_suspicion_doubts = true;
};

// AMCL's update policy: due when the odometry moved update_min_travel_m or turned
// update_min_rotation_rad since the last update (`delta`), or update_max_interval_s after it.
bool UpdateDue(const SonarLocalizerOptions& policy, const geometry::Pose2& delta, int64_t utime,
               int64_t last_update_utime);

// What the audits found so far.
struct AuditCounts {
  int audits = 0;
  int confirmed = 0;  // localized after the audit
  int rejected = 0;   // a look-alike place fit about as well: not localized yet
  int switched = 0;   // while localized, another place fit clearly better
  int suspicions = 0;           // audits started by the evidence against the estimate
  int suspicion_switched = 0;   // ...that found a place fitting the recent readings better
  int second_opinions = 0;      // periodic audits a rival won, judged again on newer readings...
  int second_opinion_cleared = 0;  // ...where the estimate fit them (no particles; `switched` else)
  int doubts_expired = 0;          // dropped unjudged: the robot did not move (audit_doubt_timeout_s)
};

class SonarLocalizer {
 public:
  // Starts global: particles uniform over the map (no initial guess).
  SonarLocalizer(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
                 const SonarLocalizerOptions& options, uint64_t seed);

  void OnOdometry(const sensors::OdometryMeasurement& odometry);
  void OnSonar(const sensors::SonarScan& scan);
  // Runs a filter update with the motion and the freshest reading of each sonar since the
  // last one, when due at utime. Returns true when it ran.
  bool Update(int64_t utime);
  // A new map / new sonar mounts (the robot's calibration): the particles are kept.
  void SetTable(std::shared_ptr<const SonarRangeTable> table);
  int SetMounts(const std::vector<robot::SonarMount>& mounts);
  // Where the other robots are (SonarMcl::SetKnownRobots), for the next updates.
  void SetKnownRobots(std::vector<KnownRobot> robots) { mcl_.SetKnownRobots(std::move(robots)); }

  // The filter's estimate; while a localization waits for its audit or is in doubt
  // (audit_suspicion_doubts), kConverging.
  MclEstimate estimate() const;
  bool in_doubt() const;
  const SonarMcl& mcl() const { return mcl_; }
  SonarMcl& mcl() { return mcl_; }
  const AuditCounts& audit_counts() const { return audit_counts_; }
  // The last audit (none yet: valid false).
  const RivalAuditResult& last_audit() const { return last_audit_; }

 private:
  enum class AuditKind { kConfirm, kPeriodic, kSuspicion, kSecondOpinion };
  struct PendingAudit {
    std::future<RivalAuditResult> result;
    AuditKind kind = AuditKind::kPeriodic;
    double since_travel_m = 0.0;  // kSuspicion: RivalAudit::travel_m() where the misfit began
    double start_travel_m = 0.0;  // RivalAudit::travel_m() when it started
    int64_t due_utime = 0;
    geometry::Pose2 odom;  // the odometry pose of the estimate audited
    uint64_t epoch = 0;
  };
  void StartAudit(AuditKind kind, int64_t utime);
  void FinishAudit();
  void ApplyAudit(const RivalAuditResult& result, const PendingAudit& audit);
  void TrackSuspicion(const geometry::Pose2& delta);
  void ClearSuspicion();
  void ExpireDoubt();
  bool SamePlace(const geometry::Pose2& a, const geometry::Pose2& b) const;

  SonarLocalizerOptions options_;
  SonarMcl mcl_;
  RivalAudit audit_;
  bool have_odometry_ = false;
  geometry::Pose2 odom_pose_, odom_at_update_;
  int64_t last_update_utime_ = -1;
  std::map<int, SonarObservation> fresh_;
  double travel_since_audit_m_ = 0.0;
  AuditCounts audit_counts_;
  RivalAuditResult last_audit_;
  std::optional<PendingAudit> pending_;
  bool need_confirm_ = false;  // localized, not confirmed by an audit yet
  uint64_t epoch_ = 0;         // +1 when the history is dropped (lost): older verdicts are void
  double suspicion_ = 0.0;          // CUSUM of the evidence against the estimate
  double suspicion_since_m_ = 0.0;  // audit_.travel_m() when it was last zero
  bool suspicious_ = false;         // crossed: an audit is due once enough readings came
  double second_opinion_since_m_ = -1.0;  // >= 0: a periodic audit's rival to be judged again
  geometry::Pose2 first_rival_, first_rival_odom_;  // that rival, and the odometry pose it was for
  int64_t now_utime_ = 0;            // the update's time
  int64_t suspicious_utime_ = 0;     // when suspicious_ was raised
  int64_t second_opinion_utime_ = 0;  // when the second opinion was asked
};

}  // namespace sonarfleet::localization
