#pragma once
// Monte Carlo localization on sonar alone (seed 000, V-B; Thrun, Burgard, Fox,
// Probabilistic Robotics ch. 8): odometry motion model, the cone measurement model as
// table lookups (SonarRangeTable + SonarLikelihood), low-variance resampling with a
// KLD-style adaptive sample count (Fox 2003), and augmented MCL's random injection
// (alpha_slow / alpha_fast) so a kidnapped robot recovers. Pure: time and data come in
// as arguments; every random draw comes from the seed.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/localization/fast_random.h"
#include "core/localization/known_robots.h"
#include "core/localization/sonar_likelihood.h"
#include "core/localization/sonar_range_table.h"
#include "core/robot/robot_model.h"

namespace sonarfleet::localization {

struct MclOptions {
  int min_particles = 1000;
  int max_particles = 5000;
  int initial_particles = 100000;  // global initialisation (uniform over free space)
  // KLD adaptation (Fox 2003): bin sizes and the bound's error / quantile.
  double kld_bin_xy_m = 0.5;
  double kld_bin_theta_rad = 10.0 * M_PI / 180.0;
  double kld_epsilon = 0.05;
  double kld_z = 2.326;  // upper 0.99 quantile of N(0,1)
  // Odometry motion model noise (Probabilistic Robotics table 5.6): alpha1..4.
  double alpha_rot_from_rot = 0.1;
  double alpha_rot_from_trans = 0.1;  // rad per m
  double alpha_trans_from_trans = 0.1;
  double alpha_trans_from_rot = 0.05;  // m per rad
  double min_trans_noise_m = 0.005;    // per update, keeps the cloud from collapsing
  double min_rot_noise_rad = 0.005;
  // The model's standard deviations grow in proportion to the step, so one long step gets
  // far more noise than the same motion in short steps (n steps of s: variance alpha D s).
  // A step longer than these is noised as that many steps of this length (variance
  // alpha x ref x step): the same spread per metre and per radian however often the filter
  // updates. The simulated robots update every ~5 cm and rarely turn more than 0.2 rad
  // between updates, so their filter is unchanged; the keyframed CARMEN logs step 0.5-1 m
  // and 15-20 deg (localize-real: 0.23 m and 13 deg of noise for a 0.7 m step, where
  // their odometry is off by 2-7 cm and 1-2 deg). <= 0: the plain model.
  double noise_step_m = 0.1;
  double noise_step_rad = 0.2;
  // Augmented MCL (Probabilistic Robotics table 8.3).
  bool random_injection = true;
  double alpha_slow = 0.002;
  double alpha_fast = 0.1;
  double max_injection_fraction = 0.25;
  // While localized, injected particles are drawn around the estimate with these standard
  // deviations instead of uniformly (0: uniformly, always), unless the caller doubts the
  // place (AllowInjectionNearEstimate). Only for a caller that searches the whole map
  // itself: SonarLocalizer sets them from SonarLocalizerOptions::near_injection_std_* when
  // its rival audit is on (the laser localizer, with none, keeps 0).
  double localized_injection_std_xy_m = 0.0;
  double localized_injection_std_theta_rad = 0.3;
  // w_slow / w_fast average the fit likelihood of this many readings (the update's mean
  // log-likelihood times this): the larger, the more a slightly worse-fitting place looks
  // like a kidnapping. At 8 a robot tracking correctly over 30 m in the classroom went
  // lost 13 times per 100 m and random injection pulled it off by 0.7 m RMSE; at 1, 2.3
  // times and 0.10 m, kidnappings recovered 74 -> 100 % (scripts/eval localize-track).
  // The cost: a wrong twin place in the symmetric office stays confirmed longer.
  double fit_readings = 1.0;
  // Resample when the effective sample size drops below this fraction of the count.
  double resample_ess_fraction = 0.5;
  // Localized when the cloud is this tight for `localized_updates` updates in a row.
  double localized_std_xy_m = 0.2;
  double localized_std_theta_rad = 8.0 * M_PI / 180.0;
  int localized_updates = 5;
  // ...and has stayed tight over this much travel (translation plus turning x 0.2 m/rad;
  // 0: off): readings repeated from one viewpoint are not independent evidence, and a
  // wrong twin shows itself as the robot moves (README, *Localization results*).
  double localized_min_travel_m = 2.0;
  double lost_std_xy_m = 0.6;  // localized until the cloud spreads beyond this...
  double lost_injection_fraction = 0.05;  // ...or the readings stop fitting (kidnapped)...
  int lost_injection_updates = 25;        // ...for this many updates in a row (not one passing robot)
  // ...and the readings' evidence (ConsistencyAt) summed over those updates says the
  // estimate is the wrong place (> 0). A place where the map fits a little worse than usual
  // (near desks) keeps augmented MCL injecting for a while; at the right place the readings
  // still agree with the map there (classroom seed 7 of localize-track: -1.3 per update
  // while 15-25 % was injected, and the filter went lost). false: the injection alone.
  bool misfit_needs_evidence = true;
  // ...or the map disagrees with the readings at the estimate: localized needs the
  // running share of agreeing readings (ConsistencyAt, averaged with weight
  // consistency_alpha) at or above localized_min_consistency, and it is lost below that
  // minus the hysteresis. To become localized a shorter reading counts as disagreeing (it
  // tells a wrong twin place from the right one); to stay localized it counts as agreeing
  // when it is closer than consistency_near_m (people and other robots in front of the
  // sonars must not make a robot lost).
  double consistency_tolerance_m = 0.15;   // |measured - expected| agreeing...
  double consistency_tolerance_per_m = 0.05;  // ...plus this per metre of expected range
  double consistency_near_m = 1.0;  // leniently, shorter readings within this agree
  double consistency_alpha = 0.2;
  // Off by default (< 0): at 0.8 it cuts false confidence in single-robot runs (Willow
  // 14 % -> 2.4 %), but in a crowded classroom the robots in front of each other's sonars
  // kept 3 of 4 agents from ever becoming localized (scripts/demo). localize-eval
  // --min-consistency 0.8 measures it.
  double localized_min_consistency = -1.0;
  double consistency_hysteresis = 0.05;
  // To stay localized, on its own: a localized filter is lost when the lenient share
  // (shorter readings within consistency_near_m agree, so robots and people in front do
  // not count) falls below this; < 0 uses localized_min_consistency - consistency_hysteresis.
  // This is what notices a kidnapping: the per-reading fit of augmented MCL hardly drops.
  double lost_min_consistency = -1.0;
  // ...or, what replaces the share above when > 0, the evidence against the
  // estimate adds up to lost_evidence: a CUSUM of per-reading log-likelihood ratios "the
  // estimate is a wrong place" : "it is the right one", summed while the cloud is tight,
  // at most once per evidence_min_motion_m of travel (a robot standing still repeats its
  // readings). The ratios were measured in the simulator (localize-eval, classroom and
  // Willow, with and without wandering robots): at the right place 91-93 % of the readings
  // agree, 3-4 % are silent where a surface faces the sonar and 2-2.5 % longer than the
  // surface; at a wrong place 63 %, 9 % and 10 %. A reading SHORTER than expected (or an
  // echo where nothing is mapped) counts for neither: robots, people and chairs in front of
  // the sonars must not make a robot lost. The sum starts over after each crossing; a
  // second crossing before the filter is localized again confirms the loss (the uniform
  // particles below). Any tight cloud is checked, so a wrong one is not localized either.
  // <= 0: the share above decides. Off by default: at 20, counting fragile echoes
  // (evidence_fragile_weight 1) it met the 2 % floor before the kidnapping in the classroom
  // and on Willow, but in the aisles between the classroom's desks it made correct robots
  // lost, and 1-2 of 3 crowded agents reached no goal (multiprocess.agents_localize_and_reach_goals).
  // Without them (the default weight 0) no robot goes lost needlessly and that test passes
  // with it (seeds 3, 5, 6), but the floor is missed again (docs/sonar-posts.md).
  double lost_evidence = -1.0;
  // With lost_evidence: a localized filter whose evidence crosses it stays localized and
  // only gets the lost_global_particles uniform particles (if its place is right they die
  // out, if not the cloud moves or spreads and is lost for that). No needless losses, but a
  // look-alike place that the likelihood fits as well is kept (README).
  bool evidence_scatter_only = false;
  double evidence_agree = -0.2;   // ln(0.77 / 0.94): an agreeing reading
  double evidence_silent = 1.0;   // ln(0.11 / 0.04): no echo from a surface facing the cone
  double evidence_longer = 1.6;   // ln(0.12 / 0.025): an echo from behind the mapped surface
  // An echo short of the mapped surface and farther than consistency_near_m (closer, it is
  // most likely a person or a robot), unless it may come off a known robot (SetKnownRobots).
  // 0.6 cut the office's false confidence from 2.9 to 1.7 % (localize-eval
  // --evidence-shorter 0.6). Without the other robots' places, robots queueing 1-2 m apart
  // in the corridor test doubted each other and jammed (2 failures in 5 runs).
  double evidence_shorter = 0.6;
  // An echo within this of a known robot's near side (or of its centre) may be off it.
  double known_robot_tolerance_m = 0.3;
  // While the cloud is tight, a reading that may be an echo off a known robot at the
  // predicted estimate is left out of the weights (it still counts in ConsistencyAt). Weighed,
  // a robot parked 2 m ahead in a corridor pulled a right cloud 1 m forward, where the map's
  // end wall is as near as that robot (the fleet's classroom corridor, seed 2: a goal
  // reported reached 0.7 m from the robot). true: weighed like any reading.
  bool weigh_known_robot_echoes = false;
  double evidence_min_motion_m = 0.04;  // travel (+ 0.2 m per rad of turning)
  // A silent or longer reading where the table's expected echo is fragile
  // (SonarRangeTable::Fragile: a desk top's corner, a post, a wall near the critical angle,
  // seen facing by fewer than 3 of the cone's rays) counts this much of its weight. Those
  // are 22 % of the classroom's readings and 40 % of Willow's; at the true pose 12 % of them
  // are silent and 13 % longer (1-2 % elsewhere). At 0 the mean evidence per reading near
  // the classroom's desks went from -0.036 to -0.14 and no half-metre patch is >= 0 (was
  // 58 of 356), 1 m off it is +0.41 (was +0.57): no needless loss in localize-eval, with
  // or without wandering robots. The cost: the look-alike places the detector caught are
  // caught by these readings too, so false confidence before the kidnapping goes back to
  // the detector-off figures (classroom 4.6 %, Willow 11 %; 0.5: 4.6 % and 4.9 %, 1: 2.0 %
  // and 2.0 % with 2 needless losses per 100 m in the classroom). docs/sonar-posts.md.
  double evidence_fragile_weight = 0.0;  // 1: counted like any other
  // When >= 0, what a silent / longer reading at a fragile echo counts instead (replacing
  // the weight above for that class).
  double evidence_fragile_silent = -1.0;
  double evidence_fragile_longer = -1.0;
  // When a localized filter found the readings no longer fit or agree (kMisfit or
  // kDisagree: kidnapped, or it was wrong) and they still do not for lost_confirm_updates
  // more updates (not a passing dip), it adds this many particles uniform over the free
  // space to its cloud, once, so the right place has particles near it again; random
  // injection alone re-converged onto the nearest look-alike place. 0: injection only.
  int lost_global_particles = 5000;
  int lost_confirm_updates = 10;
  // When the evidence (lost_evidence) confirms that the estimate is a wrong place, the
  // uniform particles replace the ones within this of the estimate.
  double lost_taboo_m = 1.0;

  // Readings of one update are not independent (same walls, same errors): their
  // log-likelihoods are scaled by this (< 1 flattens the posterior, keeping more hypotheses).
  double likelihood_exponent = 0.5;
  SonarLikelihoodOptions likelihood;
};

enum class MclState { kUninitialized, kGlobal, kConverging, kLocalized, kLost };
// Why a localized filter became lost (kNone while it has not been).
enum class MclLostReason { kNone, kSpread, kMisfit, kDisagree };
inline constexpr int kNumMclLostReasons = 4;

struct MclEstimate {
  geometry::Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, theta
  MclState state = MclState::kUninitialized;
  int num_particles = 0;
  double injection_fraction = 0.0;  // last update's random injection
  double consistency = 1.0;  // share of the last update's readings that agree with `pose` (shorter ones disagree)
  double evidence = 0.0;     // the last update's readings' ReadingAgreement::evidence at `pose`
  MclLostReason lost_reason = MclLostReason::kNone;  // the last localized -> lost transition
};

struct SonarObservation {
  int index = 0;        // sonar index (robot model mounts)
  double range_m = 0.0;
  bool echo = false;    // false: no echo within range
};

// Shares of readings that agree with the map at a pose (1 when there is no reading).
struct ReadingAgreement {
  double strict = 1.0;   // a reading shorter than expected disagrees
  double lenient = 1.0;  // a shorter reading closer than consistency_near_m agrees (an unmapped obstacle)
  double evidence = 0.0;  // log-likelihood ratio "wrong place" : "right place" (MclOptions::evidence_*)
};

struct Particle {
  float x, y, theta, log_weight;
};

class SonarMcl {
 public:
  SonarMcl(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
           const MclOptions& options, uint64_t seed);

  // Global localization: particles uniform over the free space where the robot fits.
  void InitializeUniform(int num_particles);
  void InitializeGaussian(const geometry::Pose2& mean, const Eigen::Vector3d& std_dev, int num_particles);
  // Odometry motion since the previous call, in the robot's frame at that time.
  void Predict(const geometry::Pose2& odometry_delta);
  // Weighs the particles by the readings, resamples when needed, updates the estimate.
  // hold_belief: the readings are only measured against the belief (augmented MCL's fit
  // averages, the agreement at the estimate, the lost checks); the particles and their
  // weights stay as they were, nothing is resampled (a robot standing still repeats its
  // readings: weighed again and again, they are taken as new evidence).
  void Correct(const std::vector<SonarObservation>& observations, bool hold_belief = false);
  // The same update with another measurement model (e.g. LaserLikelihoodField): for each
  // particle, weigh(particle, &fit) returns log p(z | particle), added to its log weight,
  // and sets `fit` to the likelihood that augmented MCL averages into w_slow / w_fast
  // (comparable from one update to the next). Then normalization, estimate and
  // resampling exactly as in Correct(). `consistency(pose)`, when given, says how the
  // readings agree with the map at the estimate (see ConsistencyAt); without one they are
  // taken as agreeing.
  template <typename Weigh>
  void CorrectWith(Weigh&& weigh, const std::function<ReadingAgreement(const geometry::Pose2&)>& consistency = {},
                   bool hold_belief = false) {
    if (particles_.empty()) return;
    float max_lw = -std::numeric_limits<float>::infinity();
    double sum_fit = 0.0;
    // The fit augmented MCL averages is the belief's: the particles injected at random
    // by the last resampling are left out (counted in, they lower the average by the
    // share injected, which called for as much injection again: a loop that kept a
    // correctly tracking filter injecting 25 % for a hundred updates).
    const size_t belief = std::min(fresh_begin_, particles_.size());
    for (size_t i = 0; i < particles_.size(); ++i) {
      Particle& p = particles_[i];
      double fit = 0.0;
      const double log_p = weigh(static_cast<const Particle&>(p), &fit);
      if (!hold_belief) p.log_weight += log_p;  // held: only measured
      max_lw = std::max(max_lw, p.log_weight);
      if (i < belief) sum_fit += fit;
    }
    FinishCorrection(max_lw, sum_fit / std::max<size_t>(1, belief), consistency, hold_belief);
  }
  // A new map (e.g. a new version from the fleet server): the particles are kept, so a
  // converged filter stays converged where the maps agree.
  void SetTable(std::shared_ptr<const SonarRangeTable> table);
  // New sonar mounts (e.g. a robot's calibration): the particles are kept. Mounts of an
  // index the filter was not built with are ignored (returns how many were taken).
  int SetMounts(const std::vector<robot::SonarMount>& mounts);
  // Where the other robots are now (map frame; e.g. the fleet's localized robots): an echo
  // that may come off one is not counted against the estimate (evidence_shorter). Kept
  // until the next call.
  void SetKnownRobots(std::vector<KnownRobot> robots) { known_robots_ = std::move(robots); }
  const std::vector<KnownRobot>& known_robots() const { return known_robots_; }
  // The readings Correct weighs: while the cloud is tight, all but those that may be echoes
  // off a known robot at the estimate (moved by the Predict calls since the last update);
  // all of them otherwise, or with weigh_known_robot_echoes.
  std::vector<SonarObservation> WeighedReadings(const std::vector<SonarObservation>& observations) const;
  // false: random particles are drawn uniformly even while localized (the caller doubts
  // the place, e.g. SonarLocalizer's suspicion); see localized_injection_std_xy_m.
  void AllowInjectionNearEstimate(bool allowed) { injection_near_allowed_ = allowed; }

  // A place the filter must keep telling apart from its estimate (RivalAudit): `count`
  // particles around `pose`, weighted like the best ones (capped at max_particles in all).
  void AddHypothesis(const geometry::Pose2& pose, const Eigen::Vector3d& std_dev, int count);
  // Localized -> converging: the localization is to be confirmed again (streak, travel).
  void Unconfirm();

  const SonarRangeTable& table() const { return *table_; }
  const SonarLikelihood& likelihood() const { return *likelihood_; }
  // Shared with work that outlives a SetTable (the background rival audit).
  std::shared_ptr<const SonarRangeTable> shared_table() const { return table_; }
  std::shared_ptr<const SonarLikelihood> shared_likelihood() const { return likelihood_; }
  const MclEstimate& estimate() const { return estimate_; }
  const std::vector<Particle>& particles() const { return particles_; }
  // Normalized weights of particles() (sum 1).
  std::vector<double> Weights() const;
  int updates() const { return updates_; }
  // How the readings agree with what the map predicts at `pose`: the range within
  // tolerance, or silence (or a late or very near echo) where the cone faces no surface.
  ReadingAgreement ConsistencyAt(const geometry::Pose2& pose, const std::vector<SonarObservation>& observations) const;

 private:
  struct Mount {
    float x, y, theta;
    int heading_bin;
  };
  Particle RandomParticle();
  // Augmented MCL, normalization, estimate and resampling after the weights changed.
  void FinishCorrection(float max_lw, double w_avg,
                        const std::function<ReadingAgreement(const geometry::Pose2&)>& consistency, bool hold_belief);

  void Resample(double injection_fraction);
  // Localized -> lost: the confirmation (streak, travel) starts over.
  void BecomeLost(MclLostReason reason);
  void ResetConfirmation();  // a new cloud: nothing about it is confirmed yet
  // Normalized weights into weights_ (from log weights relative to their max).
  void ComputeWeights();
  void UpdateEstimate();
  int HeadingBin(float theta) const;
  int KldCount() const;

  std::shared_ptr<const SonarRangeTable> table_;
  std::shared_ptr<const SonarLikelihood> likelihood_;
  MclOptions options_;
  std::vector<Mount> mounts_;  // by sonar index (-1 heading bin: unknown index)
  double sonar_half_angle_rad_ = 0.0;
  std::vector<KnownRobot> known_robots_;
  bool injection_near_allowed_ = true;
  std::vector<float> cos_, sin_;            // per table heading bin
  std::vector<float> fine_cos_, fine_sin_;  // 4096 bins: motion and estimates
  std::vector<double> weights_;
  FastRandom rng_;
  std::vector<Particle> particles_;
  std::vector<Particle> scratch_;
  geometry::Pose2 predicted_pose_;       // the estimate moved by the Predict calls since
  mutable std::vector<uint64_t> bin_keys_;
  mutable std::vector<uint32_t> bin_stamp_;
  mutable uint32_t stamp_ = 0;
  double w_slow_ = 0.0, w_fast_ = 0.0;
  int localized_streak_ = 0;
  bool tight_ = false;           // the last update's cloud was tight (localized_std_*)
  double tight_travel_m_ = 0.0;  // travel while the cloud stayed tight (localized_min_travel_m)
  int misfit_streak_ = 0;
  double misfit_evidence_ = 0.0;  // ReadingAgreement::evidence summed over the misfit streak
  int disagree_streak_ = 0;  // updates not localized with the readings disagreeing (lost_min_consistency)
  bool scatter_armed_ = false;  // lost since localized, lost_global_particles not added yet
  size_t fresh_begin_ = SIZE_MAX;  // particles from here on were injected at random by the last resampling
  double consistency_ewma_ = 0.0;          // shorter readings disagree
  double lenient_consistency_ewma_ = 0.0;  // shorter readings agree
  double evidence_cusum_ = 0.0;
  bool rejected_once_ = false;  // the evidence made the filter lost since it was last localized
  double evidence_motion_m_ = 0.0;  // travel (+ 0.2 m/rad of turning) since the evidence last counted
  int updates_ = 0;
  MclEstimate estimate_;
};

const char* MclStateName(MclState state);
const char* MclLostReasonName(MclLostReason reason);

}  // namespace sonarfleet::localization
