#include "core/localization/sonar_localizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/common/testing/test_grids.h"
#include "core/common/testing/test_robots.h"

namespace sonarfleet::localization {
namespace {

grid::OccupancyGrid Room(bool with_box) { return testing_support::TwinRoom(with_box); }

struct Drive {
  bool ever_localized = false;
  int64_t first_filter_localized_utime = -1;  // the filter alone says localized
  int64_t first_localized_utime = -1;         // the localizer says so
  geometry::Pose2 truth;
  MclEstimate last;
  AuditCounts audits;
  bool localized_when_standing_ends = false;
  double travel_m = 0.0;
  double kidnap_travel_m = -1.0;
  double travel_to_doubt_m = -1.0;  // after the kidnapping, until first not localized
  int wrong_after_kidnap = 0;       // updates localized more than 1 m from the truth after it
  int doubted_updates = 0;          // updates not localized once it had been
  double standing_drift_m = 0.0;    // how far the estimate moved while the robot stood still (from 1 s on)
};

struct DriveOptions {
  bool with_box = true;
  bool audit = true;
  double audit_delay_s = 1.0;
  double suspicion = 5.0;  // SonarLocalizerOptions::audit_suspicion_evidence
  bool doubts = true;      // SonarLocalizerOptions::audit_suspicion_doubts
  double switch_margin = SonarLocalizerOptions{}.audit_switch_margin;
  double second_opinion_below = SonarLocalizerOptions{}.audit_second_opinion_below;
  double doubt_timeout_s = SonarLocalizerOptions{}.audit_doubt_timeout_s;
  int legs = 4;
  int kidnap_step = -1;  // from this step on, the robot is truly 1.8 m further in +y
  int silent_step = -1;  // from this step on, for silent_steps, the even sonars hear no echo
  int silent_steps = 0;
  int stand_step = -1;  // from this step on, for stand_steps, the robot stands still
  int stand_steps = 0;
  double hold_below_travel_m = SonarLocalizerOptions{}.hold_below_travel_m;
  bool hold_only_while_fitting = SonarLocalizerOptions{}.hold_only_while_fitting;
  // While it stands, the readings are those of a place this far ahead (what a robot passing
  // in front of the sonars does to some of them).
  double stand_readings_ahead_m = 0.0;
};

DriveOptions With(bool with_box, bool audit, double audit_delay_s) {
  DriveOptions o;
  o.with_box = with_box;
  o.audit = audit;
  o.audit_delay_s = audit_delay_s;
  return o;
}

// Drives back and forth along y = 1.03 between x = 1.52 and 4.52 (12 m per 4 legs), the
// readings being what the range table predicts at the true pose; odometry is exact (and
// after options.kidnap_step it still follows the path the robot was taken off).
Drive DriveBackAndForth(const DriveOptions& options) {
  const robot::RobotModel model = testing_support::EightSonarRing();
  auto table = std::make_shared<const SonarRangeTable>(Room(options.with_box), model.sonar.model);
  SonarLocalizerOptions o;
  o.audit = options.audit;
  o.audit_delay_s = options.audit_delay_s;
  o.audit_suspicion_evidence = options.suspicion;
  o.audit_suspicion_doubts = options.doubts;
  o.audit_switch_margin = options.switch_margin;
  o.audit_second_opinion_below = options.second_opinion_below;
  o.audit_doubt_timeout_s = options.doubt_timeout_s;
  o.hold_below_travel_m = options.hold_below_travel_m;
  o.hold_only_while_fitting = options.hold_only_while_fitting;
  o.mcl.initial_particles = 30000;
  SonarLocalizer localizer(table, model, o, 7);
  std::optional<geometry::Pose2> stood_at;  // the estimate when the robot stopped
  Drive d;
  int64_t utime = 0;
  int step = 0;
  bool repeat = false;  // the last step stood still: this one is at the same place
  for (int leg = 0; leg < options.legs; ++leg) {
    const double dir = leg % 2 == 0 ? 1.0 : -1.0;
    for (int k = 0; k <= 60; ++k, ++step) {
      const bool standing = options.stand_step >= 0 && step >= options.stand_step &&
                            step < options.stand_step + options.stand_steps;
      const double x = dir > 0 ? 1.52 + 0.05 * k : 4.52 - 0.05 * k;
      const geometry::Pose2 path{x, 1.03, dir > 0 ? 0.0 : M_PI};
      if (k > 0 && !repeat) d.travel_m += 0.05;
      const bool kidnapped = options.kidnap_step >= 0 && step >= options.kidnap_step;
      if (kidnapped && d.kidnap_travel_m < 0) d.kidnap_travel_m = d.travel_m;
      d.truth = kidnapped ? geometry::Pose2{x, 2.83, path.theta} : path;
      utime += 200000;
      sensors::OdometryMeasurement odom;
      odom.utime = utime;
      odom.pose = path;  // odometry knows nothing of the kidnapping
      localizer.OnOdometry(odom);
      sensors::SonarScan scan;
      scan.utime = utime;
      const bool deaf = options.silent_step >= 0 && step >= options.silent_step &&
                        step < options.silent_step + options.silent_steps;
      const geometry::Pose2 heard =
          standing && repeat ? d.truth * geometry::Pose2(options.stand_readings_ahead_m, 0.0, 0.0) : d.truth;
      for (const auto& m : model.sonar.mounts) {
        const geometry::Pose2 s = heard * m.pose;
        const uint8_t code = table->Lookup(static_cast<float>(s.x), static_cast<float>(s.y), table->HeadingBin(s.theta));
        sensors::SonarMeasurement r;
        r.index = m.index;
        r.status = code <= SonarRangeTable::kMaxRangeCode && !(deaf && m.index % 2 == 0) ? sensors::SonarStatus::kValid
                                                                                     : sensors::SonarStatus::kNoEcho;
        r.range_m = r.status == sensors::SonarStatus::kValid ? table->CodeToRange(code) : 0.0;
        scan.readings.push_back(r);
      }
      localizer.OnSonar(scan);
      localizer.Update(utime);
      const bool localized = localizer.estimate().state == MclState::kLocalized;
      if (d.kidnap_travel_m >= 0 && !localized && d.travel_to_doubt_m < 0)
        d.travel_to_doubt_m = d.travel_m - d.kidnap_travel_m;
      if (d.kidnap_travel_m >= 0 && localized &&
          (localizer.estimate().pose.translation() - d.truth.translation()).norm() > 1.0)
        ++d.wrong_after_kidnap;
      d.doubted_updates += d.ever_localized && !localized;
      d.ever_localized |= localized;
      if (localized && d.first_localized_utime < 0) d.first_localized_utime = utime;
      if (localizer.mcl().estimate().state == MclState::kLocalized && d.first_filter_localized_utime < 0)
        d.first_filter_localized_utime = utime;
      if (options.stand_step >= 0 && step == options.stand_step + options.stand_steps - 1)
        d.localized_when_standing_ends = localized;
      // From 1 s after it stopped (the last moving update's audit verdict may come then).
      if (standing && step >= options.stand_step + 5) {
        if (!stood_at) stood_at = localizer.estimate().pose;
        d.standing_drift_m =
            std::max(d.standing_drift_m, (localizer.estimate().pose.translation() - stood_at->translation()).norm());
      }
      repeat = standing;
      if (standing) --k;
    }
  }
  d.last = localizer.estimate();
  d.audits = localizer.audit_counts();
  return d;
}

TEST(SonarLocalizerAudit, WithoutTheAuditTheFilterIsLocalizedInARoomWithATwinPlace) {
  // The premise of the next test: the filter alone commits to one of the two places.
  EXPECT_TRUE(DriveBackAndForth(With(false, false, 1.0)).ever_localized);
}

TEST(SonarLocalizerAudit, NeverLocalizedWhereTheMapHasATwinPlace) {
  for (const double delay_s : {0.0, 1.0}) {  // inside the update, on the worker thread
    SCOPED_TRACE(delay_s);
    const Drive d = DriveBackAndForth(With(false, true, delay_s));
    EXPECT_FALSE(d.ever_localized);
    EXPECT_GE(d.audits.rejected, 1);
    EXPECT_EQ(d.audits.confirmed, 0);
  }
}

TEST(SonarLocalizerAudit, ALocalizationWaitsForItsAuditOnTheWorker) {
  const Drive d = DriveBackAndForth(DriveOptions{});
  ASSERT_GE(d.first_filter_localized_utime, 0);
  ASSERT_GE(d.first_localized_utime, 0);
  // Reported localized only once the verdict is in: at least the delay after the filter.
  EXPECT_GE(d.first_localized_utime - d.first_filter_localized_utime, 1000000);
}

TEST(SonarLocalizerAudit, TheWorkerGivesTheSameRunEveryTime) {
  const Drive a = DriveBackAndForth(DriveOptions{});
  const Drive b = DriveBackAndForth(DriveOptions{});
  EXPECT_EQ(a.first_localized_utime, b.first_localized_utime);
  EXPECT_EQ(a.audits.audits, b.audits.audits);
  EXPECT_EQ(a.last.pose.x, b.last.pose.x);
  EXPECT_EQ(a.last.pose.theta, b.last.pose.theta);
}

TEST(SonarLocalizerAudit, LocalizedAtTheTruthOnceTheMapTellsThePlacesApart) {
  for (const double delay_s : {0.0, 1.0}) {
    SCOPED_TRACE(delay_s);
    const Drive d = DriveBackAndForth(With(true, true, delay_s));
    ASSERT_EQ(d.last.state, MclState::kLocalized);
    EXPECT_NEAR(d.last.pose.x, d.truth.x, 0.2);
    EXPECT_NEAR(d.last.pose.y, d.truth.y, 0.2);
    EXPECT_GE(d.audits.confirmed, 1);
  }
}

DriveOptions Kidnapped(bool doubts) {
  DriveOptions o;
  o.legs = 6;
  o.kidnap_step = 4 * 61 + 10;  // localized by then (the test above); 0.5 m into leg 5
  o.doubts = doubts;
  return o;
}

TEST(SonarLocalizerAudit, AKidnappingIsAuditedOnSuspicionAndTheOldPlaceNotTakenAgain) {
  const Drive d = DriveBackAndForth(Kidnapped(false));  // localized until the audit's verdict
  ASSERT_GE(d.kidnap_travel_m, 0.0);
  ASSERT_GE(d.travel_to_doubt_m, 0.0) << "still localized at the old place";
  EXPECT_LE(d.travel_to_doubt_m, 0.8);  // 0.5 m of readings, the audit 1 s later (without: 1.05 m)
  EXPECT_GE(d.audits.suspicion_switched, 1);
  // Never localized at the old place again (the new one has a half-turn twin: the box is
  // out of sight there, so the localization stays held back).
  EXPECT_LE(d.wrong_after_kidnap, 20);  // the first metre at most, one update per 5 cm
}

TEST(SonarLocalizerAudit, ASuspicionIsReportedAtOnceAndTheAuditStillJudges) {
  const Drive audited = DriveBackAndForth(Kidnapped(false));
  const Drive d = DriveBackAndForth(Kidnapped(true));
  ASSERT_GE(d.travel_to_doubt_m, 0.0) << "still localized at the old place";
  // In doubt from the crossing on, not from the verdict: the audit alone takes 0.7 m.
  EXPECT_LE(d.travel_to_doubt_m, 0.2);
  EXPECT_LT(d.travel_to_doubt_m, audited.travel_to_doubt_m - 0.3);
  EXPECT_LE(d.wrong_after_kidnap, 4);
  EXPECT_GE(d.audits.suspicion_switched, 1);
}

// No kidnapping: four sonars deaf (someone's hands over them) for `steps` of 5 cm, from
// where Kidnapped() would carry the robot off.
DriveOptions DeafFor(int steps) {
  DriveOptions o = Kidnapped(true);
  o.kidnap_step = -1;
  o.silent_step = 4 * 61 + 10;
  o.silent_steps = steps;
  return o;
}

void ExpectLocalizedAtTheTruth(const Drive& d) {
  ASSERT_EQ(d.last.state, MclState::kLocalized);
  EXPECT_NEAR(d.last.pose.x, d.truth.x, 0.2);
  EXPECT_NEAR(d.last.pose.y, d.truth.y, 0.2);
}

TEST(SonarLocalizerAudit, ADoubtTheAuditRejectsLeavesTheLocalization) {
  // Deaf for a metre: the right place is doubted, the audit finds no better one, and it is
  // localized again.
  DriveOptions o = DeafFor(20);
  const Drive d = DriveBackAndForth(o);
  EXPECT_GE(d.audits.suspicions, 1);
  EXPECT_EQ(d.audits.suspicion_switched, 0);
  EXPECT_GE(d.doubted_updates, 1);
  EXPECT_LE(d.doubted_updates, 40);  // the deaf metre and the audit's second
  o.doubts = false;
  EXPECT_EQ(DriveBackAndForth(o).doubted_updates, 0);
  ExpectLocalizedAtTheTruth(d);
}

TEST(SonarLocalizerAudit, APeriodicAuditsRivalGetsParticlesOnlyIfTheNewerReadingsNameItToo) {
  // Every periodic audit's rival "wins" (switch margin far below any margin): with a second
  // opinion the newer readings judge, find the estimate right, and it stays localized;
  // without, each win gives the rival particles and revokes the localization.
  DriveOptions o;
  o.legs = 6;
  o.switch_margin = -1e6;
  o.second_opinion_below = 1e9;
  const Drive d = DriveBackAndForth(o);
  EXPECT_GE(d.audits.second_opinions, 1);
  EXPECT_GE(d.audits.second_opinion_cleared, 1);
  EXPECT_EQ(d.audits.switched, 0);
  ExpectLocalizedAtTheTruth(d);
  o.second_opinion_below = -1e9;  // no second opinion
  const Drive at_once = DriveBackAndForth(o);
  EXPECT_EQ(at_once.audits.second_opinions, 0);
  EXPECT_GE(at_once.audits.switched, 1);
}

TEST(SonarLocalizerAudit, ADoubtOfARobotThatStandsStillIsDroppedAfterAWhile) {
  // Deaf for the last 0.4 m before the robot stops: in doubt, with no newer readings to
  // judge by. After audit_doubt_timeout_s (5 s, 25 steps) it is localized again, and it
  // stays so once it moves on.
  DriveOptions o = DeafFor(8);
  o.stand_step = o.silent_step + 8;
  o.stand_steps = 40;  // 8 s
  const Drive d = DriveBackAndForth(o);
  EXPECT_GE(d.audits.doubts_expired, 1);
  EXPECT_GE(d.doubted_updates, 1);
  EXPECT_TRUE(d.localized_when_standing_ends);
  ExpectLocalizedAtTheTruth(d);
  o.doubt_timeout_s = 0.0;  // never dropped: still in doubt when it moves on
  EXPECT_FALSE(DriveBackAndForth(o).localized_when_standing_ends);
}

// A localized robot standing still (an idle fleet robot, one waiting for traffic) hears the
// same readings again, or readings that something passing in front changes: the belief is
// held (SonarLocalizerOptions::hold_below_travel_m), so the estimate stays put, and once it
// drives on it tracks as before. Reweighed and resampled every update, the cloud follows.
TEST(SonarLocalizerStill, ALocalizedRobotStandingStillKeepsItsEstimate) {
  DriveOptions o;
  o.legs = 3;
  o.stand_step = 90;  // localized by then (ExpectLocalizedAtTheTruth)
  o.stand_steps = 100;  // 20 s
  o.stand_readings_ahead_m = 0.1;
  const Drive held = DriveBackAndForth(o);
  EXPECT_TRUE(held.localized_when_standing_ends);
  EXPECT_LT(held.standing_drift_m, 0.002);
  ExpectLocalizedAtTheTruth(held);
  o.hold_below_travel_m = 0.0;
  const double drift = DriveBackAndForth(o).standing_drift_m;
  EXPECT_GT(drift, 0.04) << "every update weighs: the cloud follows the readings (6 cm)";
}

// Picked up while it stands (kidnapped 1.8 m across the room): the readings stop fitting, so
// the standing updates are weighed again (hold_only_while_fitting) and the old place is not
// kept as long as when every standing update only measured.
TEST(SonarLocalizerStill, ARobotPickedUpWhileStandingIsWeighedAtOnce) {
  DriveOptions o;
  o.legs = 3;
  o.stand_step = 90;
  o.stand_steps = 100;
  o.kidnap_step = 100;  // 2 s after it stopped
  const Drive fitting = DriveBackAndForth(o);
  o.hold_only_while_fitting = false;
  const Drive always = DriveBackAndForth(o);
  // Steps localized more than 1 m off after the kidnapping: 76 against 152.
  EXPECT_LT(fitting.wrong_after_kidnap, 0.7 * always.wrong_after_kidnap);
}

}  // namespace
}  // namespace sonarfleet::localization
