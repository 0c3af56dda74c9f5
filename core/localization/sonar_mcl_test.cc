#include "core/localization/sonar_mcl.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/common/testing/test_grids.h"
#include "core/common/testing/test_robots.h"
#include "core/sensors/range_scene.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::localization {
namespace {

using testing_support::LRoom;

robot::RobotModel Model() { return testing_support::EightSonarRing(); }

// Readings the robot at `pose` gets, from the simulator's noisy cone model.
std::vector<SonarObservation> Observe(const sensors::RangeScene& scene, const robot::RobotModel& m,
                                      const geometry::Pose2& pose, std::mt19937_64& rng) {
  std::vector<SonarObservation> obs;
  for (const auto& mount : m.sonar.mounts) {
    const auto e = sensors::SimulateSonarEcho(scene, pose * mount.pose, m.sonar.model, rng);
    obs.push_back({mount.index, e.range_m, e.status == sensors::SonarStatus::kValid});
  }
  return obs;
}

class SonarMclTest : public ::testing::Test {
 protected:
  SonarMclTest()
      : map_(LRoom()),
        scene_(grid::DistanceField(map_, {true, 1e9}), {}),
        model_(Model()),
        table_(std::make_shared<SonarRangeTable>(map_, model_.sonar.model)) {}

  // Drives a loop through the room; returns the final error after `laps` of it.
  struct Outcome {
    double err_xy, err_theta;
    MclState state;
  };
  // `after_update` (optional) sees every update with the true pose.
  // It starts at `start`, heading for corner `first_corner` of the loop.
  Outcome DriveLoop(SonarMcl& mcl, uint64_t seed, int steps,
                    const std::function<void(const geometry::Pose2&)>& after_update = {},
                    const geometry::Pose2& start = {1.2, 1.2, 0.0}, int first_corner = 1) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> slip(0.0, 0.01);
    // A rectangle in the L's long part, 5 cm steps.
    const std::vector<Eigen::Vector2d> corners = {{1.2, 1.2}, {6.5, 1.2}, {6.5, 2.8}, {1.2, 2.8}};
    geometry::Pose2 truth = start;
    int corner = first_corner;
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector2d to = corners[corner] - truth.translation();
      geometry::Pose2 step;
      const double heading = std::atan2(to.y(), to.x());
      const double turn = geometry::NormalizeAngle(heading - truth.theta);
      if (std::abs(turn) > 0.05) {
        step = {0.0, 0.0, std::clamp(turn, -0.3, 0.3)};
      } else {
        step = {std::min(0.05, to.norm()), 0.0, turn};
        if (to.norm() < 0.06) corner = (corner + 1) % corners.size();
      }
      truth = truth * step;
      // Odometry sees the step with a little slip.
      const geometry::Pose2 odom(step.x * (1 + slip(rng)), step.y, step.theta * (1 + slip(rng)));
      mcl.Predict(odom);
      mcl.Correct(Observe(scene_, model_, truth, rng));
      if (after_update) after_update(truth);
    }
    const auto& e = mcl.estimate();
    return {(e.pose.translation() - truth.translation()).norm(),
            std::abs(geometry::NormalizeAngle(e.pose.theta - truth.theta)), e.state};
  }

  grid::OccupancyGrid map_;
  sensors::RangeScene scene_;
  robot::RobotModel model_;
  std::shared_ptr<SonarRangeTable> table_;
};

TEST_F(SonarMclTest, GlobalLocalizationFromAUniformPrior) {
  for (uint64_t seed : {1, 2, 3}) {
    SonarMcl mcl(table_, model_, MclOptions{}, seed);
    mcl.InitializeUniform(20000);
    const Outcome o = DriveLoop(mcl, seed, 400);  // ~14 m of driving and turning
    EXPECT_EQ(o.state, MclState::kLocalized) << "seed " << seed;
    // The sonar model's noise (~1-2 cm) and the table's 10 cm cells: a few cm.
    EXPECT_LT(o.err_xy, 0.15) << "seed " << seed;
    EXPECT_LT(o.err_theta, 5.0 * M_PI / 180.0) << "seed " << seed;
    EXPECT_LE(mcl.estimate().num_particles, MclOptions{}.max_particles);
  }
}

// Readings from one viewpoint, repeated while the robot stands still, are not independent
// evidence: with MclOptions::localized_min_travel_m (2 m by default), however tight the
// cloud gets, "localized" waits for that much travel (with the gate off, the same standing
// updates are enough); driving, it comes (GlobalLocalizationWithTheTravelGate).
TEST_F(SonarMclTest, LocalizedOnlyAfterTravellingWithATightCloud) {
  std::mt19937_64 rng(4);
  const geometry::Pose2 standing(1.2, 1.2, 0.0);
  for (const double min_travel : {0.0, 2.0}) {
    MclOptions o;
    o.localized_min_travel_m = min_travel;
    SonarMcl mcl(table_, model_, o, 4);
    mcl.InitializeGaussian(standing, {0.05, 0.05, 0.02}, 2000);
    // (15: well past localized_updates, short of lost_injection_updates.)
    for (int k = 0; k < 15; ++k) {
      mcl.Predict({0.0, 0.0, 0.0});
      mcl.Correct(Observe(scene_, model_, standing, rng));
    }
    if (min_travel == 0.0) {
      EXPECT_EQ(mcl.estimate().state, MclState::kLocalized) << "the gate off: standing updates suffice";
      continue;
    }
    EXPECT_NE(mcl.estimate().state, MclState::kLocalized) << "15 standing updates";
  }
  // (Driving off after many standing updates meets random injection first: those updates
  // raised w_slow, a fit a moving robot's readings do not keep up.)
}

TEST_F(SonarMclTest, GlobalLocalizationWithTheTravelGate) {
  MclOptions o;
  o.localized_min_travel_m = 2.0;
  SonarMcl mcl(table_, model_, o, 2);
  mcl.InitializeUniform(20000);
  const Outcome out = DriveLoop(mcl, 2, 400);
  EXPECT_EQ(out.state, MclState::kLocalized);
  EXPECT_LT(out.err_xy, 0.15);
}

// The spread of the cloud (x along the motion, y across, theta) after `steps` odometry
// steps of `step` each, from a point.
Eigen::Vector3d SpreadAfter(const std::shared_ptr<SonarRangeTable>& table, const robot::RobotModel& model,
                            const MclOptions& options, int steps, const geometry::Pose2& step) {
  SonarMcl mcl(table, model, options, 5);
  mcl.InitializeGaussian({2.0, 2.0, 0.0}, {0.0, 0.0, 0.0}, 5000);
  for (int k = 0; k < steps; ++k) mcl.Predict(step);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (const Particle& p : mcl.particles()) {
    const Eigen::Vector3d v(p.x, p.y, geometry::NormalizeAngle(p.theta));
    mean += v;
    sq += v.cwiseProduct(v);
  }
  const double n = static_cast<double>(mcl.particles().size());
  mean /= n;
  return (sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
}

TEST_F(SonarMclTest, OneLongOdometryStepSpreadsTheCloudAsMuchAsTheSameMotionInReferenceSteps) {
  // 1 m straight, or 0.8 rad of turning on the spot: in steps of noise_step_m / _rad (and
  // shorter) or in one, as the keyframed CARMEN logs give it.
  for (const bool turn : {false, true}) {
    MclOptions o;
    o.min_trans_noise_m = o.min_rot_noise_rad = 0.0;  // per update: not per metre
    const double ref = turn ? o.noise_step_rad : o.noise_step_m, total = turn ? 0.8 : 1.0;
    const auto step = [&](double v) { return turn ? geometry::Pose2(0.0, 0.0, v) : geometry::Pose2(v, 0.0, 0.0); };
    const int n = static_cast<int>(std::lround(total / ref));
    const Eigen::Vector3d in_refs = SpreadAfter(table_, model_, o, n, step(ref));
    const Eigen::Vector3d in_halves = SpreadAfter(table_, model_, o, 2 * n, step(0.5 * ref));
    const Eigen::Vector3d one = SpreadAfter(table_, model_, o, 1, step(total));
    const int k = turn ? 2 : 0;  // what the motion spreads: the heading when turning, else along it
    const char* what = turn ? "turning" : "straight";
    EXPECT_NEAR(one[k], in_refs[k], 0.1 * in_refs[k]) << what;
    // Steps shorter than the reference keep the plain model's lower noise.
    EXPECT_LT(in_halves[k], in_refs[k]) << what;
    // Across the motion (heading noise x distance): one step's heading error acts over all
    // of it, the steps' errors over what is left (sqrt(3) for a random walk).
    if (!turn) {
      EXPECT_LT(one[1], 2.0 * in_refs[1]) << what;
    }
    // The plain model: the long step's noise grows with its square.
    o.noise_step_m = o.noise_step_rad = 0.0;
    const Eigen::Vector3d plain = SpreadAfter(table_, model_, o, 1, step(total));
    EXPECT_GT(plain[k], 1.8 * in_refs[k]) << what;
  }
}

TEST_F(SonarMclTest, TrackingFromAKnownPoseStaysAccurate) {
  SonarMcl mcl(table_, model_, MclOptions{}, 7);
  mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.1, 0.1, 0.05}, 2000);
  const Outcome o = DriveLoop(mcl, 7, 300);
  EXPECT_EQ(o.state, MclState::kLocalized);
  EXPECT_LT(o.err_xy, 0.15);
}

// A localized filter whose readings stop fitting for a moment gets random particles; with
// localized_injection_std_xy_m they are drawn around the estimate, not over the whole map.
TEST_F(SonarMclTest, WhileLocalizedInjectedParticlesCanBeKeptNearTheEstimate) {
  const auto far_after_a_surprise = [&](double std_xy, bool allowed) {
    MclOptions o;
    o.localized_injection_std_xy_m = std_xy;
    SonarMcl mcl(table_, model_, o, 7);
    mcl.AllowInjectionNearEstimate(allowed);
    mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.1, 0.1, 0.05}, 2000);
    DriveLoop(mcl, 7, 80);  // localized along the L's long side
    EXPECT_EQ(mcl.estimate().state, MclState::kLocalized);
    std::mt19937_64 rng(3);
    for (int k = 0; k < 5; ++k) {  // readings of another place
      mcl.Predict({0.0, 0.0, 0.0});
      mcl.Correct(Observe(scene_, model_, {6.0, 2.0, 1.5 + 0.1 * k}, rng));
    }
    EXPECT_GT(mcl.estimate().injection_fraction, 0.0);
    int far = 0;
    for (const auto& p : mcl.particles())
      far += std::hypot(p.x - mcl.estimate().pose.x, p.y - mcl.estimate().pose.y) > 1.5;
    return far;
  };
  EXPECT_GT(far_after_a_surprise(0.0, true), 10) << "uniform injection: all over the room";
  EXPECT_EQ(far_after_a_surprise(0.3, true), 0) << "5 standard deviations";
  EXPECT_GT(far_after_a_surprise(0.3, false), 10) << "the caller doubts the place: uniform again";
}

// Augmented MCL keeps injecting where the map fits a little worse than usual (the L's
// notch); that alone does not make a filter at the right place lost, unless the readings'
// evidence says it is the wrong place (misfit_needs_evidence).
TEST_F(SonarMclTest, InjectingAtTheRightPlaceIsNoMisfitLossWhileTheReadingsAgree) {
  const auto needless_misfits = [&](bool needs_evidence) {
    MclOptions o;
    o.misfit_needs_evidence = needs_evidence;
    SonarMcl mcl(table_, model_, o, 7);
    mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.1, 0.1, 0.05}, 2000);
    int losses = 0;
    MclState was = MclState::kUninitialized;
    DriveLoop(mcl, 7, 300, [&](const geometry::Pose2& truth) {
      const auto& e = mcl.estimate();
      losses += was == MclState::kLocalized && e.state == MclState::kLost && e.lost_reason == MclLostReason::kMisfit &&
                (e.pose.translation() - truth.translation()).norm() < 0.3;
      was = e.state;
    });
    return losses;
  };
  EXPECT_GE(needless_misfits(false), 1) << "the injection alone";
  EXPECT_EQ(needless_misfits(true), 0);
}

TEST_F(SonarMclTest, KeepsAConvergedCloudWhenANewMapVersionArrives) {
  SonarMcl mcl(table_, model_, MclOptions{}, 9);
  mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.05, 0.05, 0.02}, 2000);
  DriveLoop(mcl, 9, 300);
  const auto before = mcl.estimate();
  ASSERT_EQ(before.state, MclState::kLocalized);
  mcl.SetTable(std::make_shared<SonarRangeTable>(map_, model_.sonar.model));
  EXPECT_EQ(mcl.estimate().state, MclState::kLocalized);
  EXPECT_NEAR(mcl.estimate().pose.x, before.pose.x, 1e-9);
  EXPECT_EQ(mcl.particles().size(), static_cast<size_t>(before.num_particles));
}

TEST_F(SonarMclTest, SameSeedSameResult) {
  auto run = [&](uint64_t seed) {
    SonarMcl mcl(table_, model_, MclOptions{}, seed);
    mcl.InitializeUniform(5000);
    DriveLoop(mcl, 4, 50);
    return std::make_pair(mcl.estimate().pose.x, mcl.estimate().pose.y);
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST_F(SonarMclTest, ReadingsAgreeWithTheMapAtTheTruePoseOnly) {
  SonarMcl mcl(table_, model_, MclOptions{}, 5);
  std::mt19937_64 rng(5);
  double at_truth = 0.0, off = 0.0, crowd_strict = 0.0, crowd_lenient = 0.0;
  double evidence_truth = 0.0, evidence_off = 0.0, evidence_crowd_max = -1e9;
  const int n = 50;
  for (int k = 0; k < n; ++k) {
    const geometry::Pose2 truth(1.5 + 0.08 * k, 1.5 + 0.02 * k, 0.1 * k);
    const auto obs = Observe(scene_, model_, truth, rng);
    at_truth += mcl.ConsistencyAt(truth, obs).strict / n;
    off += mcl.ConsistencyAt(truth * geometry::Pose2(1.0, 0.5, 0.0), obs).strict / n;
    // Something 25 cm in front of every sonar (a crowd of robots): strictly nothing agrees,
    // leniently everything does.
    auto crowded = obs;
    for (auto& o : crowded) o = {o.index, 0.25, true};
    const ReadingAgreement a = mcl.ConsistencyAt(truth, crowded);
    crowd_strict += a.strict / n;
    crowd_lenient += a.lenient / n;
    evidence_truth += mcl.ConsistencyAt(truth, obs).evidence / n;
    evidence_off += mcl.ConsistencyAt(truth * geometry::Pose2(1.0, 0.5, 0.0), obs).evidence / n;
    evidence_crowd_max = std::max(evidence_crowd_max, a.evidence);
  }
  // Per update of 8 readings: each agreeing one counts -0.2, so at the truth the sum
  // drifts down; 1.1 m off, silent and longer readings (+1.0, +1.6) push it up.
  EXPECT_LT(evidence_truth, -1.0);
  EXPECT_GT(evidence_off, 0.5);
  EXPECT_LE(evidence_crowd_max, 0.0) << "shorter readings are never evidence against the place";
  EXPECT_LT(crowd_strict, 0.5) << "only sonars facing a wall 25 cm away agree";
  EXPECT_DOUBLE_EQ(crowd_lenient, 1.0) << "something close in front explains every reading";
  // Noise of a few cm and rare dropouts against a 15 cm tolerance: nearly all agree at
  // the truth; 1.1 m off, the walls are elsewhere for most of the 8 cones.
  EXPECT_GT(at_truth, 0.85);
  EXPECT_LT(off, 0.6);
}

// An echo far short of the mapped wall is evidence against the place (evidence_shorter),
// unless another robot whose place is known may have sent it.
TEST_F(SonarMclTest, AFarShorterEchoOffAKnownRobotIsNoEvidence) {
  SonarMcl mcl(table_, model_, MclOptions{}, 5);
  std::mt19937_64 rng(5);
  const geometry::Pose2 truth(6.0, 1.5, 0.0);  // the front sonar faces the east wall 1.8 m away
  const auto front = std::min_element(model_.sonar.mounts.begin(), model_.sonar.mounts.end(),
                                      [](const auto& a, const auto& b) { return std::abs(a.pose.theta) < std::abs(b.pose.theta); });
  const geometry::Pose2 sensor = truth * front->pose;
  auto obs = Observe(scene_, model_, truth, rng);
  const double clear = mcl.ConsistencyAt(truth, obs).evidence;
  for (auto& o : obs)
    if (o.index == front->index) o = {o.index, 1.1, true};  // a robot 1.25 m ahead, between the sonar and the wall
  const double blocked = mcl.ConsistencyAt(truth, obs).evidence;
  EXPECT_NEAR(blocked - clear, MclOptions{}.evidence_shorter - MclOptions{}.evidence_agree, 1e-9)
      << "unknown, it counts against the place";
  mcl.SetKnownRobots({{(sensor * geometry::Pose2(1.25, 0.1, 0.0)).translation(), 0.15}});
  EXPECT_NEAR(mcl.ConsistencyAt(truth, obs).evidence - clear, -MclOptions{}.evidence_agree, 1e-9)
      << "known, it counts for nothing";
  mcl.SetKnownRobots({{(truth * geometry::Pose2(-1.25, 0.0, 0.0)).translation(), 0.15}});
  EXPECT_NEAR(mcl.ConsistencyAt(truth, obs).evidence, blocked, 1e-9) << "a robot behind explains nothing in front";
  mcl.SetKnownRobots({});
  EXPECT_NEAR(mcl.ConsistencyAt(truth, obs).evidence, blocked, 1e-9);
}

// Correct(..., hold_belief): the readings are measured against the belief, which stays as
// it was (a robot standing still hears the same readings again: no new evidence).
TEST_F(SonarMclTest, AHeldCorrectionMeasuresTheReadingsAndKeepsTheParticles) {
  SonarMcl mcl(table_, model_, MclOptions{}, 7);
  mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.1, 0.1, 0.05}, 2000);
  DriveLoop(mcl, 7, 80);
  ASSERT_EQ(mcl.estimate().state, MclState::kLocalized);
  const std::vector<Particle> before = mcl.particles();
  std::mt19937_64 rng(3);
  const auto elsewhere = Observe(scene_, model_, {6.0, 2.0, 1.5}, rng);  // readings of another place
  mcl.Correct(elsewhere, /*hold_belief=*/true);
  const geometry::Pose2 estimate = mcl.estimate().pose;
  for (int k = 0; k < 4; ++k) mcl.Correct(elsewhere, /*hold_belief=*/true);
  ASSERT_EQ(mcl.particles().size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(mcl.particles()[i].x, before[i].x);
    EXPECT_EQ(mcl.particles()[i].theta, before[i].theta);
  }
  EXPECT_EQ(mcl.estimate().pose.x, estimate.x);
  EXPECT_LT(mcl.estimate().consistency, 0.6) << "measured: most readings disagree with the estimate";
  EXPECT_GT(mcl.estimate().injection_fraction, 0.0) << "measured: augmented MCL's fit dropped";
  mcl.Correct(elsewhere);  // weighed, the same readings change the belief
  double moved = 0.0;
  for (size_t i = 0; i < before.size() && i < mcl.particles().size(); ++i)
    moved = std::max<double>(moved, std::hypot(mcl.particles()[i].x - before[i].x, mcl.particles()[i].y - before[i].y));
  EXPECT_GT(moved, 0.0);
}

// A robot parked ahead, between the front sonar and the east wall: weighed, its echo pulls a
// right cloud toward the wall (there the wall is as near as the robot); known to the filter
// (SetKnownRobots), it is left out of the weights while the cloud is tight.
TEST_F(SonarMclTest, AnEchoOffAKnownRobotDoesNotPullATightCloud) {
  const auto shift = [&](bool weigh, bool robot) {
    MclOptions o;
    o.weigh_known_robot_echoes = weigh;
    SonarMcl mcl(table_, model_, o, 5);
    const geometry::Pose2 truth(6.0, 1.5, 0.0);  // the front sonar faces the east wall 1.8 m away
    // Spread along x as a cloud gets along a corridor, and still tight.
    mcl.InitializeGaussian(truth, {0.15, 0.03, 0.02}, 2000);
    const auto front = std::min_element(model_.sonar.mounts.begin(), model_.sonar.mounts.end(), [](const auto& a, const auto& b) {
      return std::abs(a.pose.theta) < std::abs(b.pose.theta);
    });
    const geometry::Pose2 sensor = truth * front->pose;
    std::mt19937_64 rng(5);
    double wall_m = 0.0;
    for (const auto& r : Observe(scene_, model_, truth, rng))
      if (r.index == front->index) wall_m = r.range_m;
    const double robot_m = wall_m - 0.25;  // its near side 25 cm before the wall
    mcl.SetKnownRobots({{(sensor * geometry::Pose2(robot_m + 0.15, 0.0, 0.0)).translation(), 0.15}});
    mcl.Predict({0.0, 0.0, 0.0});
    mcl.Correct(Observe(scene_, model_, truth, rng));  // tight from here on
    for (int k = 0; k < 10; ++k) {
      auto obs = Observe(scene_, model_, truth, rng);
      for (auto& r : obs)
        if (robot && r.index == front->index) r = {r.index, robot_m, true};
      mcl.Predict({0.0, 0.0, 0.0});
      mcl.Correct(obs);
    }
    return mcl.estimate().pose.x - truth.x;
  };
  const double clear = shift(false, false), weighed = shift(true, true), left_out = shift(false, true);
  EXPECT_GT(weighed - clear, 0.15) << "pulled toward the wall";
  EXPECT_NEAR(left_out, clear, 0.03) << "as if the way ahead were clear";
}

// A tight cloud in the wrong place (what a symmetric building or a kidnapping leaves)
// must not be reported as localized just because it is tight.
TEST_F(SonarMclTest, ATightCloudThatTheReadingsContradictIsNotLocalized) {
  MclOptions gated;
  gated.localized_min_consistency = 0.8;  // off by default (see MclOptions)
  for (uint64_t seed : {1, 2}) {
    SonarMcl mcl(table_, model_, gated, seed);
    // The loop starts at (1.2, 1.2); the cloud is put 2 m away along it, tight.
    mcl.InitializeGaussian({3.2, 2.4, 0.0}, {0.03, 0.03, 0.01}, 2000);
    int false_localized = 0, updates = 0;
    DriveLoop(mcl, seed, 300, [&](const geometry::Pose2& truth) {
      ++updates;
      const auto& e = mcl.estimate();
      false_localized += e.state == MclState::kLocalized && (e.pose.translation() - truth.translation()).norm() > 1.0;
    });
    EXPECT_LE(false_localized, 1) << "seed " << seed << ", " << updates << " updates";
  }
}

// A kidnapping (the robot carried 5.5 m, from the loop's far corner back to its start, while
// localized):
// the readings stop agreeing with the map at the old estimate, so the filter goes lost,
// spreads uniform particles (lost_global_particles) and is localized again at the true
// place only after travelling localized_min_travel_m with a tight cloud there.
TEST_F(SonarMclTest, AKidnappedFilterGoesLostAndIsLocalizedAgainWhereTheRobotIs) {
  MclOptions o;
  o.localized_min_travel_m = 2.0;
  o.lost_evidence = 20.0;
  o.lost_global_particles = 10000;
  for (uint64_t seed : {1, 2}) {
    SonarMcl mcl(table_, model_, o, seed);
    mcl.InitializeGaussian({1.2, 1.2, 0.0}, {0.05, 0.05, 0.02}, 2000);
    ASSERT_EQ(DriveLoop(mcl, seed, 150).state, MclState::kLocalized) << "seed " << seed;
    int false_localized = 0, lost = 0;
    MclState was = MclState::kLocalized;
    const Outcome after = DriveLoop(mcl, seed + 10, 400, [&](const geometry::Pose2& truth) {
      const auto& e = mcl.estimate();
      false_localized += e.state == MclState::kLocalized && (e.pose.translation() - truth.translation()).norm() > 1.0;
      lost += was == MclState::kLocalized && e.state == MclState::kLost;
      was = e.state;
    }, {1.2, 1.2, 0.0}, 1);
    EXPECT_GE(lost, 1) << "seed " << seed;
    // The evidence needs a few updates to add up to lost_evidence.
    EXPECT_LE(false_localized, 15) << "seed " << seed;
    EXPECT_EQ(after.state, MclState::kLocalized) << "seed " << seed;
    EXPECT_LT(after.err_xy, 0.15) << "seed " << seed;
  }
}

// A map with no free space where the robot fits (a sparse sonar map: thin free cones in
// unknown space) has no cells to sample: the filter spreads over the whole map instead of
// indexing an empty list (this crashed on the real-log maps).
TEST(SonarMclNoRoom, UniformInitializationWithoutRobotCellsStaysOnTheMap) {
  grid::GridGeometry g;
  g.resolution_m = 0.05;
  g.width = 40, g.height = 30;
  grid::OccupancyGrid map(g);
  for (int cx = 10; cx < 30; ++cx) map.SetProbability(cx, 15, 0.05);  // one free row in unknown
  const robot::RobotModel model = Model();
  auto table = std::make_shared<SonarRangeTable>(map, model.sonar.model);
  ASSERT_TRUE(table->robot_cells().empty());
  SonarMcl mcl(table, model, {}, 5);
  mcl.InitializeUniform(500);
  ASSERT_EQ(mcl.particles().size(), 500u);
  for (const auto& p : mcl.particles()) {
    EXPECT_GE(p.x, g.origin.x);
    EXPECT_LE(p.x, g.origin.x + g.width_m());
    EXPECT_GE(p.y, g.origin.y);
    EXPECT_LE(p.y, g.origin.y + g.height_m());
  }
  // Random injection draws from the same (empty) list.
  const std::vector<SonarObservation> obs = {{0, 1.0, true}, {1, 1.0, true}};
  for (int i = 0; i < 20; ++i) {
    mcl.Predict({0.05, 0.0, 0.0});
    mcl.Correct(obs);
  }
  EXPECT_FALSE(mcl.particles().empty());
}

TEST(FastRandom, NormalTableHasUnitVarianceAndUniformIsInRange) {
  FastRandom rng(3);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    sum += z;
    sum2 += z * z;
    const float u = rng.Uniform();
    ASSERT_GE(u, 0.f);
    ASSERT_LT(u, 1.f);
  }
  // Mean within 5 sigma/sqrt(n); the table cuts tails beyond ~3.5 sigma, losing < 1% variance.
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace sonarfleet::localization
