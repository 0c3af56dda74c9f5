#include "core/localization/sonar_mcl.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/localization/travel.h"

namespace sonarfleet::localization {

namespace {

constexpr float kTwoPi = static_cast<float>(2.0 * M_PI);
constexpr int kFineBins = 4096;              // 0.09 deg: trigonometry by table in the hot loops
constexpr float kFinePerRad = static_cast<float>(kFineBins / (2.0 * M_PI));

int FineBin(float theta) {
  int b = static_cast<int>(theta * kFinePerRad + (theta >= 0 ? 0.5f : -0.5f));
  b %= kFineBins;
  return b < 0 ? b + kFineBins : b;
}

float WrapAngle(float a) {
  if (a >= static_cast<float>(M_PI)) a -= kTwoPi;
  if (a < -static_cast<float>(M_PI)) a += kTwoPi;
  return a;
}

}  // namespace

const char* MclStateName(MclState s) {
  switch (s) {
    case MclState::kUninitialized: return "uninitialized";
    case MclState::kGlobal: return "global";
    case MclState::kConverging: return "converging";
    case MclState::kLocalized: return "localized";
    case MclState::kLost: return "lost";
  }
  return "?";
}

const char* MclLostReasonName(MclLostReason r) {
  switch (r) {
    case MclLostReason::kNone: return "none";
    case MclLostReason::kSpread: return "the particle cloud spread";
    case MclLostReason::kMisfit: return "the readings stopped fitting the map (kidnapped?)";
    case MclLostReason::kDisagree: return "the map disagrees with the readings at the estimate";
  }
  return "?";
}

SonarMcl::SonarMcl(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
                   const MclOptions& options, uint64_t seed)
    : options_(options), rng_(seed) {
  int max_index = 0;
  for (const auto& m : model.sonar.mounts) max_index = std::max(max_index, m.index);
  mounts_.assign(max_index + 1, Mount{0.f, 0.f, 0.f, -1});
  sonar_half_angle_rad_ = model.sonar.model.half_angle_rad;
  SetTable(std::move(table));
  SetMounts(model.sonar.mounts);
  fine_cos_.resize(kFineBins);
  fine_sin_.resize(kFineBins);
  for (int b = 0; b < kFineBins; ++b) {
    fine_cos_[b] = static_cast<float>(std::cos(2.0 * M_PI * b / kFineBins));
    fine_sin_[b] = static_cast<float>(std::sin(2.0 * M_PI * b / kFineBins));
  }
  bin_keys_.assign(1 << 16, 0);
  bin_stamp_.assign(1 << 16, 0);
}

int SonarMcl::SetMounts(const std::vector<robot::SonarMount>& mounts) {
  int taken = 0;
  for (const auto& m : mounts) {
    if (m.index < 0 || m.index >= static_cast<int>(mounts_.size())) continue;
    mounts_[m.index] = {static_cast<float>(m.pose.x), static_cast<float>(m.pose.y), static_cast<float>(m.pose.theta),
                        table_->HeadingBin(m.pose.theta)};
    ++taken;
  }
  return taken;
}

void SonarMcl::SetTable(std::shared_ptr<const SonarRangeTable> table) {
  assert(table && !table->robot_cells().empty());
  table_ = std::move(table);
  likelihood_ = std::make_shared<const SonarLikelihood>(*table_, options_.likelihood);
  const int bins = table_->heading_bins();
  cos_.resize(bins);
  sin_.resize(bins);
  for (int b = 0; b < bins; ++b) {
    cos_[b] = static_cast<float>(std::cos(2.0 * M_PI * b / bins));
    sin_[b] = static_cast<float>(std::sin(2.0 * M_PI * b / bins));
  }
}

Particle SonarMcl::RandomParticle() {
  const auto& cells = table_->robot_cells();
  const auto& g = table_->geometry();
  if (cells.empty())  // no room anywhere (a map the agent refuses): the whole map, never a crash
    return {static_cast<float>(g.origin.x + rng_.Uniform() * g.width_m()),
            static_cast<float>(g.origin.y + rng_.Uniform() * g.height_m()), (rng_.Uniform() - 0.5f) * kTwoPi, 0.f};
  const int32_t c = cells[rng_.Below(static_cast<uint32_t>(cells.size()))];
  const int cx = c % g.width, cy = c / g.width;
  const float cell = static_cast<float>(g.resolution_m);
  return {static_cast<float>(g.origin.x) + (cx + rng_.Uniform()) * cell,
          static_cast<float>(g.origin.y) + (cy + rng_.Uniform()) * cell,
          (rng_.Uniform() - 0.5f) * kTwoPi, 0.f};
}

void SonarMcl::InitializeUniform(int n) {
  // Stratified over the free cells in memory order: as uniform as random draws but with
  // less variance, and the first update reads the table almost sequentially.
  particles_.resize(static_cast<size_t>(std::max(1, n)));
  const auto& cells = table_->robot_cells();
  const auto& g = table_->geometry();
  const float cell = static_cast<float>(g.resolution_m);
  const double per_particle = static_cast<double>(cells.size()) / particles_.size();
  for (size_t i = 0; i < particles_.size() && cells.empty(); ++i) particles_[i] = RandomParticle();
  for (size_t i = 0; i < particles_.size() && !cells.empty(); ++i) {
    const size_t k = std::min(cells.size() - 1, static_cast<size_t>((i + rng_.Uniform()) * per_particle));
    const int cx = cells[k] % g.width, cy = cells[k] / g.width;
    particles_[i] = {static_cast<float>(g.origin.x) + (cx + rng_.Uniform()) * cell,
                     static_cast<float>(g.origin.y) + (cy + rng_.Uniform()) * cell,
                     (rng_.Uniform() - 0.5f) * kTwoPi, 0.f};
  }
  weights_.assign(particles_.size(), 1.0 / particles_.size());
  ResetConfirmation();
  UpdateEstimate();
  estimate_.state = MclState::kGlobal;
}

void SonarMcl::InitializeGaussian(const geometry::Pose2& mean, const Eigen::Vector3d& sd, int n) {
  particles_.resize(static_cast<size_t>(std::max(1, n)));
  for (auto& p : particles_) {
    p = {static_cast<float>(mean.x + sd.x() * rng_.Normal()), static_cast<float>(mean.y + sd.y() * rng_.Normal()),
         WrapAngle(static_cast<float>(mean.theta + sd.z() * rng_.Normal())), 0.f};
  }
  weights_.assign(particles_.size(), 1.0 / particles_.size());
  ResetConfirmation();
  UpdateEstimate();
  estimate_.state = MclState::kConverging;
}

void SonarMcl::AddHypothesis(const geometry::Pose2& pose, const Eigen::Vector3d& sd, int count) {
  count = std::min(count, options_.max_particles);
  if (count <= 0 || particles_.empty()) return;
  float max_lw = -std::numeric_limits<float>::infinity();
  for (const auto& p : particles_) max_lw = std::max(max_lw, p.log_weight);
  for (int k = 0; k < count; ++k) {
    particles_.push_back({static_cast<float>(pose.x + sd.x() * rng_.Normal()),
                          static_cast<float>(pose.y + sd.y() * rng_.Normal()),
                          WrapAngle(static_cast<float>(pose.theta + sd.z() * rng_.Normal())), max_lw});
  }
  ComputeWeights();
}

void SonarMcl::Unconfirm() {
  localized_streak_ = 0;
  tight_travel_m_ = 0.0;
  if (estimate_.state == MclState::kLocalized) estimate_.state = MclState::kConverging;
}

void SonarMcl::ResetConfirmation() {
  w_slow_ = w_fast_ = 0.0;
  localized_streak_ = misfit_streak_ = disagree_streak_ = 0;
  misfit_evidence_ = 0.0;
  rejected_once_ = false;
  tight_ = false;
  tight_travel_m_ = 0.0;
  consistency_ewma_ = lenient_consistency_ewma_ = evidence_cusum_ = evidence_motion_m_ = 0.0;
  fresh_begin_ = SIZE_MAX;
  scatter_armed_ = false;
}

void SonarMcl::Predict(const geometry::Pose2& d) {
  predicted_pose_ = predicted_pose_ * d;
  // Odometry model (Probabilistic Robotics table 5.6) on the delta: rot1, trans, rot2.
  const double trans = std::hypot(d.x, d.y);
  const double motion = FilterTravel(d);
  if (tight_) tight_travel_m_ += motion;
  evidence_motion_m_ += motion;
  const double rot1 = trans < 1e-4 ? 0.0 : std::atan2(d.y, d.x);
  const double rot2 = geometry::NormalizeAngle(d.theta - rot1);
  // Driving backwards: the model measures rot1 from the backward direction.
  const bool backward = std::abs(rot1) > M_PI / 2;
  const double r1 = backward ? geometry::NormalizeAngle(rot1 - M_PI) : rot1;
  const double r2 = backward ? geometry::NormalizeAngle(rot2 - M_PI) : rot2;
  const double signed_trans = backward ? -trans : trans;
  // Squares of the motions, or motion x reference beyond the reference (noise_step_*).
  const auto sq = [](double v, double ref) {
    const double a = std::abs(v);
    return ref > 0.0 && a > ref ? a * ref : a * a;
  };
  const double tt = sq(trans, options_.noise_step_m);
  const double rr1 = sq(r1, options_.noise_step_rad), rr2 = sq(r2, options_.noise_step_rad);
  const float sd_r1 = static_cast<float>(std::sqrt(options_.alpha_rot_from_rot * rr1 + options_.alpha_rot_from_trans * tt) +
                                         options_.min_rot_noise_rad);
  const float sd_t = static_cast<float>(std::sqrt(options_.alpha_trans_from_trans * tt +
                                                  options_.alpha_trans_from_rot * (rr1 + rr2)) +
                                        options_.min_trans_noise_m);
  const float sd_r2 = static_cast<float>(std::sqrt(options_.alpha_rot_from_rot * rr2 + options_.alpha_rot_from_trans * tt) +
                                         options_.min_rot_noise_rad);
  for (auto& p : particles_) {
    const float h1 = static_cast<float>(r1) + sd_r1 * rng_.Normal();
    const float t = static_cast<float>(signed_trans) + sd_t * rng_.Normal();
    const float h2 = static_cast<float>(r2) + sd_r2 * rng_.Normal();
    const float a = p.theta + h1;
    const int b = FineBin(a);
    p.x += t * fine_cos_[b];
    p.y += t * fine_sin_[b];
    p.theta = WrapAngle(WrapAngle(a) + h2);
  }
}

std::vector<SonarObservation> SonarMcl::WeighedReadings(const std::vector<SonarObservation>& observations) const {
  if (options_.weigh_known_robot_echoes || known_robots_.empty() || !tight_) return observations;
  const geometry::Pose2& pose = predicted_pose_;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  std::vector<SonarObservation> out;
  out.reserve(observations.size());
  for (const auto& o : observations) {
    const bool mounted = o.index >= 0 && o.index < static_cast<int>(mounts_.size()) && mounts_[o.index].heading_bin >= 0;
    if (mounted && o.echo) {
      const Mount& m = mounts_[o.index];
      const geometry::Pose2 sensor(pose.x + c * m.x - s * m.y, pose.y + s * m.x + c * m.y, pose.theta + m.theta);
      if (EchoFromKnownRobot(sensor, sonar_half_angle_rad_, o.range_m, known_robots_, options_.known_robot_tolerance_m))
        continue;
    }
    out.push_back(o);
  }
  return out;
}

void SonarMcl::Correct(const std::vector<SonarObservation>& all_observations, bool hold_belief) {
  if (particles_.empty()) return;
  const std::vector<SonarObservation> observations = WeighedReadings(all_observations);
  // One column of the likelihood table per reading: log p(z_k | code) for all codes.
  struct Column {
    float x, y;
    int heading_bin;
    float log_p[256];
    // For augmented MCL's fit measure: a reading shorter than expected counts as if it
    // matched (people, chairs, other robots explain it), so a neighbour does not look
    // like a kidnapping; long readings and missing echoes still count.
    float log_p_fit[256];
  };
  std::vector<Column> cols;
  cols.reserve(observations.size());
  for (const auto& o : observations) {
    if (o.index < 0 || o.index >= static_cast<int>(mounts_.size()) || mounts_[o.index].heading_bin < 0) continue;
    Column c;
    c.x = mounts_[o.index].x;
    c.y = mounts_[o.index].y;
    c.heading_bin = mounts_[o.index].heading_bin;
    const int z = likelihood_->ReadingCode(o.range_m, o.echo);
    for (int code = 0; code < 256; ++code) {
      const auto u = static_cast<uint8_t>(code);
      c.log_p[code] = static_cast<float>(options_.likelihood_exponent) * likelihood_->LogLikelihood(u, z);
      const bool shorter = code <= SonarRangeTable::kMaxRangeCode && z < code &&
                           z != likelihood_->no_echo_code();
      c.log_p_fit[code] = shorter ? static_cast<float>(options_.likelihood_exponent) *
                                        likelihood_->LogLikelihood(u, std::min(code, likelihood_->no_echo_code() - 1))
                                  : c.log_p[code];
    }
    cols.push_back(c);
  }
  if (cols.empty()) return;

  const int bins = table_->heading_bins();
  const SonarRangeTable& table = *table_;
  const float fit_scale = static_cast<float>(options_.fit_readings) / static_cast<float>(cols.size());
  CorrectWith([&](const Particle& p, double* fit_likelihood) {
    const int hb = HeadingBin(p.theta);
    const float c = cos_[hb], s = sin_[hb];
    float ll = 0.f, fit = 0.f;
    for (const Column& col : cols) {
      const float sx = p.x + c * col.x - s * col.y;
      const float sy = p.y + s * col.x + c * col.y;
      int sb = hb + col.heading_bin;
      if (sb >= bins) sb -= bins;
      const uint8_t code = table.Lookup(sx, sy, sb);
      ll += col.log_p[code];
      fit += col.log_p_fit[code];
    }
    // Scaled to a fixed number of readings, so updates with fewer readings compare.
    *fit_likelihood = std::exp(fit * fit_scale);
    return ll;
  }, [&](const geometry::Pose2& pose) { return ConsistencyAt(pose, all_observations); }, hold_belief);
}

void SonarMcl::FinishCorrection(float max_lw, double w_avg,
                                const std::function<ReadingAgreement(const geometry::Pose2&)>& consistency,
                                bool hold_belief) {
  ++updates_;

  // Augmented MCL: long- and short-term averages of the measurement likelihood.
  if (w_slow_ == 0.0) {
    w_slow_ = w_fast_ = w_avg;
  } else {
    w_slow_ += options_.alpha_slow * (w_avg - w_slow_);
    w_fast_ += options_.alpha_fast * (w_avg - w_fast_);
  }
  const double injection = options_.random_injection && w_slow_ > 0
                               ? std::clamp(1.0 - w_fast_ / w_slow_, 0.0, options_.max_injection_fraction)
                               : 0.0;

  // Normalize in the log domain; effective sample size decides on resampling.
  for (auto& p : particles_) p.log_weight -= max_lw;
  ComputeWeights();
  double sum2 = 0.0;
  for (double w : weights_) sum2 += w * w;
  const double ess = 1.0 / sum2;
  // The estimate is the weighted posterior, before resampling adds random particles.
  estimate_.injection_fraction = injection;
  UpdateEstimate();
  const ReadingAgreement agreement = consistency ? consistency(estimate_.pose) : ReadingAgreement{};
  estimate_.consistency = agreement.strict;
  estimate_.evidence = agreement.evidence;
  consistency_ewma_ += options_.consistency_alpha * (agreement.strict - consistency_ewma_);
  lenient_consistency_ewma_ += options_.consistency_alpha * (agreement.lenient - lenient_consistency_ewma_);
  const double lost_below = options_.lost_min_consistency >= 0.0
                                ? options_.lost_min_consistency
                                : options_.localized_min_consistency - options_.consistency_hysteresis;
  bool evidence_confirms = false, evidence_scatter = false;
  if (options_.lost_evidence > 0) {
    // Evidence that the estimate is the wrong place, summed while the cloud is tight (a
    // spread cloud's mean is no place): CUSUM of per-reading log-likelihood ratios.
    // Readings of a robot standing still repeat the same surfaces, so they count once.
    if (!tight_) {
      evidence_cusum_ = 0.0;
    } else if (evidence_motion_m_ >= options_.evidence_min_motion_m) {
      evidence_cusum_ = std::max(0.0, evidence_cusum_ + agreement.evidence);
      evidence_motion_m_ = 0.0;
    }
    if (evidence_cusum_ > options_.lost_evidence) {
      // Each crossing is new evidence (the sum starts over): the first makes the filter
      // lost, a second one before it is localized again confirms it was no passing dip.
      evidence_cusum_ = 0.0;
      if (options_.evidence_scatter_only && estimate_.state == MclState::kLocalized) {
        evidence_scatter = true;  // look elsewhere, but stay localized unless the cloud moves
      } else {
        evidence_confirms = rejected_once_;
        rejected_once_ = true;
        if (estimate_.state != MclState::kLost) BecomeLost(MclLostReason::kDisagree);
      }
    }
  } else {
    const bool disagree = lenient_consistency_ewma_ < lost_below;
    if (estimate_.state == MclState::kLocalized && disagree) {
      // The cloud is tight, but the map does not agree with the readings there.
      BecomeLost(MclLostReason::kDisagree);
    }
    // Lost, and the readings still disagree with the map at the estimate: kidnapped (or
    // wrong all along), not a passing dip.
    disagree_streak_ = estimate_.state != MclState::kLocalized && disagree ? disagree_streak_ + 1 : 0;
  }
  const bool too_many = static_cast<int>(particles_.size()) > options_.max_particles;
  if (!hold_belief) fresh_begin_ = SIZE_MAX;  // weighed once, the injected particles are part of the belief
  const bool resample =
      !hold_belief && (too_many || ess < options_.resample_ess_fraction * particles_.size() || injection > 0.0);
  if (resample) Resample(injection);
  // The readings stopped fitting the cloud (w_fast << w_slow): whatever its spread,
  // the filter no longer knows where it is.
  misfit_streak_ = injection > options_.lost_injection_fraction ? misfit_streak_ + 1 : 0;
  misfit_evidence_ = misfit_streak_ > 0 ? misfit_evidence_ + agreement.evidence : 0.0;
  const bool misfit_is_evidence = !options_.misfit_needs_evidence || misfit_evidence_ > 0.0;
  if (misfit_streak_ >= options_.lost_injection_updates && misfit_is_evidence) {
    localized_streak_ = 0;
    if (estimate_.state == MclState::kLocalized) BecomeLost(MclLostReason::kMisfit);
  }
  const bool misfit_confirmed = estimate_.lost_reason == MclLostReason::kMisfit &&
                                estimate_.state != MclState::kLocalized &&
                                misfit_streak_ >= options_.lost_injection_updates + options_.lost_confirm_updates;
  const bool scatter = evidence_scatter ||
                       (scatter_armed_ && (evidence_confirms || disagree_streak_ >= options_.lost_confirm_updates ||
                                           misfit_confirmed));
  if (scatter && options_.lost_global_particles > 0) {
    scatter_armed_ = false;
    if (!resample) Resample(0.0);  // equal weights, so the uniform ones weigh as much
    fresh_begin_ = std::min(fresh_begin_, particles_.size());
    if (evidence_confirms && options_.lost_taboo_m > 0) {
      // The readings still say the estimate is the wrong place: drop the cloud there, or
      // it wins again over the few uniform particles near the right place.
      size_t kept = 0, kept_old = 0;
      const double r2 = options_.lost_taboo_m * options_.lost_taboo_m;
      for (size_t i = 0; i < particles_.size(); ++i) {
        const double dx = particles_[i].x - estimate_.pose.x, dy = particles_[i].y - estimate_.pose.y;
        if (dx * dx + dy * dy < r2) continue;
        kept_old += i < fresh_begin_;
        particles_[kept++] = particles_[i];
      }
      particles_.resize(kept);
      fresh_begin_ = kept_old;
    }
    for (int k = 0; k < options_.lost_global_particles; ++k) particles_.push_back(RandomParticle());
    weights_.assign(particles_.size(), 1.0 / particles_.size());
  }
}

void SonarMcl::BecomeLost(MclLostReason reason) {
  scatter_armed_ = true;
  disagree_streak_ = 0;
  estimate_.state = MclState::kLost;
  estimate_.lost_reason = reason;
  localized_streak_ = 0;
  tight_travel_m_ = 0.0;
}

ReadingAgreement SonarMcl::ConsistencyAt(const geometry::Pose2& pose, const std::vector<SonarObservation>& observations) const {
  const SonarRangeTable& table = *table_;
  const int bins = table.heading_bins();
  const int hb = table.HeadingBin(pose.theta);
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double step = table.options().range_step_m;
  int agree = 0, shorter = 0, counted = 0;
  double evidence = 0.0;
  for (const auto& o : observations) {
    if (o.index < 0 || o.index >= static_cast<int>(mounts_.size()) || mounts_[o.index].heading_bin < 0) continue;
    const Mount& m = mounts_[o.index];
    int sb = hb + m.heading_bin;
    if (sb >= bins) sb -= bins;
    const float sx = static_cast<float>(pose.x + c * m.x - s * m.y), sy = static_cast<float>(pose.y + s * m.x + c * m.y);
    const uint8_t code = table.Lookup(sx, sy, sb);
    // A fragile expected echo (a corner or post few rays see) missed is weak evidence.
    const bool fragile = table.Fragile(sx, sy, sb);
    const double w = options_.evidence_fragile_weight;
    const double if_silent = !fragile ? options_.evidence_silent
                             : options_.evidence_fragile_silent >= 0 ? options_.evidence_fragile_silent
                                                                     : w * options_.evidence_silent;
    const double if_longer = !fragile ? options_.evidence_longer
                             : options_.evidence_fragile_longer >= 0 ? options_.evidence_fragile_longer
                                                                     : w * options_.evidence_longer;
    const int z = likelihood_->ReadingCode(o.range_m, o.echo);
    const bool silent = z == likelihood_->no_echo_code();
    // An echo that may come off a known robot is explained like one close in front.
    const auto off_known_robot = [&] {
      return !known_robots_.empty() &&
             EchoFromKnownRobot(geometry::Pose2(sx, sy, pose.theta + m.theta), sonar_half_angle_rad_, z * step,
                                known_robots_, options_.known_robot_tolerance_m);
    };
    bool ok = false;
    if (code > SonarRangeTable::kMaxRangeCode) {
      // Nothing facing the cone: silence, a late echo off a grazed surface, or something close.
      ok = silent || code == SonarRangeTable::kGrazingOnly || z * step < 1.0;
      evidence += ok ? options_.evidence_agree : 0.0;
      shorter += !ok && (z * step < options_.consistency_near_m || off_known_robot());  // something unmapped in front
    } else if (silent) {
      evidence += if_silent;
    } else {
      // A shorter reading is counted both ways (strict: disagrees, lenient: agrees).
      const double expected = code * step;
      ok = std::abs(z * step - expected) <=
           options_.consistency_tolerance_m + options_.consistency_tolerance_per_m * expected;
      // Leniently, only what is close in front: another robot or a person nearby.
      const bool near = z * step < std::min(expected, options_.consistency_near_m) ||
                        (!ok && z * step < expected && off_known_robot());
      shorter += !ok && near;
      evidence += ok                    ? options_.evidence_agree
                  : z * step > expected ? if_longer
                  : near                ? 0.0
                                        : options_.evidence_shorter;
    }
    agree += ok;
    ++counted;
  }
  if (counted == 0) return {};
  return {static_cast<double>(agree) / counted, static_cast<double>(agree + shorter) / counted, evidence};
}

int SonarMcl::KldCount() const {
  // Number of occupied (x, y, theta) bins among particles carrying weight, through an
  // open-addressing set reset by a stamp.
  if (++stamp_ == 0) {
    std::fill(bin_stamp_.begin(), bin_stamp_.end(), 0);
    stamp_ = 1;
  }
  const float inv_xy = static_cast<float>(1.0 / options_.kld_bin_xy_m);
  const float inv_th = static_cast<float>(1.0 / options_.kld_bin_theta_rad);
  const float min_lw = std::log(1e-4f / particles_.size());
  const size_t mask = bin_keys_.size() - 1;
  int k = 0;
  for (const auto& p : particles_) {
    if (p.log_weight < min_lw) continue;
    // Offsets keep the bin coordinates positive, so truncation is flooring.
    const uint64_t key = (static_cast<uint64_t>(static_cast<int64_t>(p.x * inv_xy + 65536.f) & 0xFFFFF) << 40) |
                         (static_cast<uint64_t>(static_cast<int64_t>(p.y * inv_xy + 65536.f) & 0xFFFFF) << 20) |
                         (static_cast<uint64_t>(static_cast<int64_t>(p.theta * inv_th + 64.f) & 0xFFFFF));
    size_t h = (key * 0x9E3779B97F4A7C15ULL) >> 48;
    while (true) {
      h &= mask;
      if (bin_stamp_[h] != stamp_) {
        bin_stamp_[h] = stamp_;
        bin_keys_[h] = key;
        ++k;
        break;
      }
      if (bin_keys_[h] == key) break;
      ++h;
    }
    if (k > static_cast<int>(mask / 2)) break;  // more bins than we could ever need particles for
  }
  if (k <= 1) return options_.min_particles;
  // Fox 2003, eq. (10): Wilson-Hilferty approximation of the chi-square quantile.
  const double km1 = k - 1;
  const double a = 2.0 / (9.0 * km1);
  const double n = km1 / (2.0 * options_.kld_epsilon) * std::pow(1.0 - a + std::sqrt(a) * options_.kld_z, 3);
  return static_cast<int>(std::clamp(n, static_cast<double>(options_.min_particles),
                                     static_cast<double>(options_.max_particles)));
}

void SonarMcl::Resample(double injection_fraction) {
  const int m = KldCount();
  const int injected = static_cast<int>(std::lround(injection_fraction * m));
  const int drawn = m - injected;
  // Low-variance (systematic) resampling, Probabilistic Robotics table 4.4, on the
  // normalized weights_ of this update.
  scratch_.clear();
  scratch_.reserve(m);
  const double step = 1.0 / drawn;
  double target = rng_.Uniform() * step;
  double cumulative = weights_[0];
  size_t i = 0;
  const size_t last = particles_.size() - 1;
  for (int k = 0; k < drawn; ++k) {
    while (cumulative < target && i < last) cumulative += weights_[++i];
    Particle p = particles_[i];
    p.log_weight = 0.f;
    scratch_.push_back(p);
    target += step;
  }
  fresh_begin_ = scratch_.size();
  const bool local = options_.localized_injection_std_xy_m > 0.0 && injection_near_allowed_ &&
                     estimate_.state == MclState::kLocalized;
  const geometry::Pose2& at = estimate_.pose;
  for (int k = 0; k < injected; ++k) {
    if (!local) {
      scratch_.push_back(RandomParticle());
      continue;
    }
    scratch_.push_back({static_cast<float>(at.x + options_.localized_injection_std_xy_m * rng_.Normal()),
                        static_cast<float>(at.y + options_.localized_injection_std_xy_m * rng_.Normal()),
                        WrapAngle(static_cast<float>(at.theta + options_.localized_injection_std_theta_rad * rng_.Normal())),
                        0.f});
  }
  particles_.swap(scratch_);
}

int SonarMcl::HeadingBin(float theta) const {
  const int bins = table_->heading_bins();
  // Nearest table bin (as SonarRangeTable::HeadingBin), through the fine bin.
  return static_cast<int>((static_cast<int64_t>(FineBin(theta)) * bins + kFineBins / 2) / kFineBins) % bins;
}

void SonarMcl::ComputeWeights() {
  weights_.resize(particles_.size());
  float max_lw = -std::numeric_limits<float>::infinity();
  for (const auto& p : particles_) max_lw = std::max(max_lw, p.log_weight);
  double sum = 0.0;
  for (size_t i = 0; i < particles_.size(); ++i) sum += (weights_[i] = std::exp(particles_[i].log_weight - max_lw));
  const double inv = 1.0 / sum;
  for (auto& w : weights_) w *= inv;
}

std::vector<double> SonarMcl::Weights() const {
  std::vector<double> w(particles_.size());
  double sum = 0.0;
  float max_lw = -std::numeric_limits<float>::infinity();
  for (const auto& p : particles_) max_lw = std::max(max_lw, p.log_weight);
  for (size_t i = 0; i < w.size(); ++i) sum += (w[i] = std::exp(static_cast<double>(particles_[i].log_weight - max_lw)));
  for (auto& v : w) v /= sum;
  return w;
}

void SonarMcl::UpdateEstimate() {
  if (weights_.size() != particles_.size()) ComputeWeights();
  const std::vector<double>& w = weights_;
  double mx = 0, my = 0, mc = 0, ms = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const int b = FineBin(particles_[i].theta);
    mx += w[i] * particles_[i].x;
    my += w[i] * particles_[i].y;
    mc += w[i] * fine_cos_[b];
    ms += w[i] * fine_sin_[b];
  }
  const double mt = std::atan2(ms, mc);
  // Second moments accumulated directly (no per-particle matrices).
  double sxx = 0, sxy = 0, syy = 0, sxt = 0, syt = 0, stt = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const double dx = particles_[i].x - mx, dy = particles_[i].y - my;
    double dt = particles_[i].theta - mt;
    if (dt >= M_PI) dt -= 2 * M_PI;
    if (dt < -M_PI) dt += 2 * M_PI;
    sxx += w[i] * dx * dx;
    sxy += w[i] * dx * dy;
    syy += w[i] * dy * dy;
    sxt += w[i] * dx * dt;
    syt += w[i] * dy * dt;
    stt += w[i] * dt * dt;
  }
  Eigen::Matrix3d cov;
  cov << sxx, sxy, sxt, sxy, syy, syt, sxt, syt, stt;
  estimate_.pose = {mx, my, mt};
  predicted_pose_ = estimate_.pose;
  estimate_.covariance = cov;
  estimate_.num_particles = static_cast<int>(particles_.size());

  const double std_xy = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                                                    cov.topLeftCorner<2, 2>()).eigenvalues().maxCoeff()));
  const double std_theta = std::sqrt(cov(2, 2));
  const bool tight = std_xy < options_.localized_std_xy_m && std_theta < options_.localized_std_theta_rad;
  localized_streak_ = tight ? localized_streak_ + 1 : 0;
  tight_ = tight;
  if (!tight) tight_travel_m_ = 0.0;
  MclState& s = estimate_.state;
  if (s == MclState::kLocalized) {
    if (std_xy > options_.lost_std_xy_m) BecomeLost(MclLostReason::kSpread);
  } else if (localized_streak_ >= options_.localized_updates &&
             consistency_ewma_ >= options_.localized_min_consistency &&
             tight_travel_m_ >= options_.localized_min_travel_m) {
    s = MclState::kLocalized;
    rejected_once_ = false;
  } else if (s != MclState::kUninitialized && std_xy < 1.0) {
    s = MclState::kConverging;
  } else if (s == MclState::kConverging && std_xy >= 1.0) {
    s = MclState::kLost;
  }
}

}  // namespace sonarfleet::localization
