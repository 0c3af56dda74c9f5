#include "core/localization/sonar_localizer.h"

#include <cmath>
#include <utility>

#include "core/localization/travel.h"

namespace sonarfleet::localization {

namespace {

std::vector<AuditMount> AuditMounts(const std::vector<robot::SonarMount>& mounts) {
  std::vector<AuditMount> out;
  for (const auto& m : mounts) out.push_back({m.index, m.pose});
  return out;
}

// Random particles near the estimate only when the audit searches the map.
MclOptions FilterOptions(const SonarLocalizerOptions& o) {
  MclOptions m = o.mcl;
  m.localized_injection_std_xy_m = o.audit ? o.near_injection_std_xy_m : 0.0;
  m.localized_injection_std_theta_rad = o.near_injection_std_theta_rad;
  return m;
}

}  // namespace

bool UpdateDue(const SonarLocalizerOptions& o, const geometry::Pose2& delta, int64_t utime,
               int64_t last_update_utime) {
  return std::hypot(delta.x, delta.y) >= o.update_min_travel_m || std::abs(delta.theta) >= o.update_min_rotation_rad ||
         (utime - last_update_utime) * 1e-6 >= o.update_max_interval_s;
}

SonarLocalizer::SonarLocalizer(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
                               const SonarLocalizerOptions& options, uint64_t seed)
    : options_(options),
      mcl_(std::move(table), model, FilterOptions(options), seed),
      audit_(options.audit_options, AuditMounts(model.sonar.mounts)) {
  mcl_.InitializeUniform(options_.mcl.initial_particles);
}

void SonarLocalizer::SetTable(std::shared_ptr<const SonarRangeTable> table) { mcl_.SetTable(std::move(table)); }

int SonarLocalizer::SetMounts(const std::vector<robot::SonarMount>& mounts) {
  audit_.SetMounts(AuditMounts(mounts));
  return mcl_.SetMounts(mounts);
}

void SonarLocalizer::OnOdometry(const sensors::OdometryMeasurement& odometry) {
  odom_pose_ = odometry.pose;
  if (!have_odometry_) odom_at_update_ = odom_pose_;
  have_odometry_ = true;
}

void SonarLocalizer::OnSonar(const sensors::SonarScan& scan) {
  for (const auto& r : scan.readings) fresh_[r.index] = {r.index, r.range_m, r.status == sensors::SonarStatus::kValid};
}

bool SonarLocalizer::Update(int64_t utime) {
  if (!have_odometry_ || fresh_.empty()) return false;
  if (last_update_utime_ < 0) last_update_utime_ = utime - static_cast<int64_t>(options_.update_max_interval_s * 1e6);
  const geometry::Pose2 delta = geometry::Between(odom_at_update_, odom_pose_);
  if (!UpdateDue(options_, delta, utime, last_update_utime_)) return false;
  std::vector<SonarObservation> obs;
  obs.reserve(fresh_.size());
  for (const auto& [index, o] : fresh_) obs.push_back(o);
  fresh_.clear();
  const MclState before = mcl_.estimate().state;
  // Suspected of being the wrong place (kidnapped?): random particles from the whole map
  // again, as the audit searches it.
  mcl_.AllowInjectionNearEstimate(!(suspicious_ || (pending_ && pending_->kind == AuditKind::kSuspicion)));
  // Standing still, localized and not in doubt, with readings that do not say the estimate
  // is the wrong place: the same readings again are no new evidence (the step, too small to
  // count, is kept for the next update). In doubt, or when the readings stop fitting (a
  // robot picked up while it stood), they are weighed as ever.
  const bool hold = before == MclState::kLocalized && !in_doubt() && FilterTravel(delta) < options_.hold_below_travel_m &&
                    (!options_.hold_only_while_fitting || mcl_.ConsistencyAt(mcl_.estimate().pose, obs).evidence <= 0.0);
  if (!hold) mcl_.Predict(delta);
  mcl_.Correct(obs, hold);
  if (!hold) odom_at_update_ = odom_pose_;
  last_update_utime_ = utime;
  if (options_.audit) {
    // Echoes off known robots are no evidence for or against a place (SonarMcl::Correct).
    std::vector<std::pair<int, double>> readings;
    readings.reserve(obs.size());
    for (const auto& o : mcl_.WeighedReadings(obs)) readings.emplace_back(o.index, o.echo ? o.range_m : -1.0);
    audit_.AddScan(odom_pose_, readings);
    if (!hold) travel_since_audit_m_ += FilterTravel(delta);
    const MclState now = mcl_.estimate().state;
    if (before == MclState::kLocalized && now != MclState::kLocalized) {
      audit_.Clear();  // lost (kidnapped?): the readings before may be of another place
      need_confirm_ = false;
      ++epoch_;
    } else if (now == MclState::kLocalized && before != MclState::kLocalized) {
      need_confirm_ = true;
    }
    now_utime_ = utime;
    TrackSuspicion(hold ? geometry::Pose2() : delta);
    ExpireDoubt();
    if (pending_ && utime >= pending_->due_utime) FinishAudit();
    if (!pending_ && mcl_.estimate().state == MclState::kLocalized) {
      if (need_confirm_) {
        StartAudit(AuditKind::kConfirm, utime);
      } else if (suspicious_ && audit_.travel_m() - suspicion_since_m_ >= options_.audit_suspicion_min_m) {
        StartAudit(AuditKind::kSuspicion, utime);
      } else if (second_opinion_since_m_ >= 0.0 &&
                 audit_.travel_m() - second_opinion_since_m_ >= options_.audit_second_opinion_m) {
        StartAudit(AuditKind::kSecondOpinion, utime);
      } else if (travel_since_audit_m_ >= options_.audit_period_m) {
        StartAudit(AuditKind::kPeriodic, utime);
      }
    }
  }
  return true;
}

void SonarLocalizer::TrackSuspicion(const geometry::Pose2& delta) {
  const bool watching = options_.audit_suspicion_evidence > 0.0 && !need_confirm_ &&
                        mcl_.estimate().state == MclState::kLocalized;
  if (!watching) {
    ClearSuspicion();
    second_opinion_since_m_ = -1.0;
    return;
  }
  // A robot standing still repeats its readings: they count once.
  if (FilterTravel(delta) < 0.01) return;
  suspicion_ += mcl_.estimate().evidence;
  if (suspicion_ <= 0.0) {
    suspicion_ = 0.0;
    suspicion_since_m_ = audit_.travel_m();
  }
  if (suspicion_ > options_.audit_suspicion_evidence && !suspicious_) {
    suspicious_ = true;
    suspicious_utime_ = now_utime_;
  }
}

void SonarLocalizer::ExpireDoubt() {
  // A robot that stands still (an idle fleet robot waits until it is localized) brings no
  // newer readings to judge by: after a while, as MCL says.
  const auto expired = [&](int64_t since) {
    return options_.audit_doubt_timeout_s > 0.0 && now_utime_ - since > options_.audit_doubt_timeout_s * 1e6;
  };
  if (suspicious_ && expired(suspicious_utime_)) {
    ClearSuspicion();
    ++audit_counts_.doubts_expired;
  }
  if (second_opinion_since_m_ >= 0.0 && expired(second_opinion_utime_)) {
    second_opinion_since_m_ = -1.0;
    ++audit_counts_.doubts_expired;
  }
}

void SonarLocalizer::ClearSuspicion() {
  suspicion_ = 0.0;
  suspicion_since_m_ = audit_.travel_m();
  suspicious_ = false;
}

void SonarLocalizer::StartAudit(AuditKind kind, int64_t utime) {
  PendingAudit p;
  p.kind = kind;
  if (kind == AuditKind::kSuspicion) {
    p.since_travel_m = suspicion_since_m_;
    ClearSuspicion();
    ++audit_counts_.suspicions;
  } else if (kind == AuditKind::kSecondOpinion) {
    p.since_travel_m = second_opinion_since_m_;
    second_opinion_since_m_ = -1.0;
  } else {
    travel_since_audit_m_ = 0.0;
    if (audit_.history_m() < options_.audit_min_history_m) {  // nothing to judge yet: as MCL says
      need_confirm_ = false;
      return;
    }
  }
  // A suspicion is judged on the readings since the misfit began only, a second opinion on
  // those since the audit it doubts.
  const bool recent = kind == AuditKind::kSuspicion || kind == AuditKind::kSecondOpinion;
  const RivalAudit audit = recent ? audit_.Since(audit_.travel_m() - p.since_travel_m) : audit_;
  const geometry::Pose2 estimate = mcl_.estimate().pose;
  p.odom = odom_pose_;
  p.epoch = epoch_;
  p.start_travel_m = audit_.travel_m();
  if (options_.audit_delay_s <= 0.0) {
    ApplyAudit(audit.Audit(estimate, mcl_.table(), mcl_.likelihood()), p);
    return;
  }
  p.result = std::async(std::launch::async, [audit, estimate, table = mcl_.shared_table(),
                                              likelihood = mcl_.shared_likelihood()] {
    return audit.Audit(estimate, *table, *likelihood);
  });
  p.due_utime = utime + static_cast<int64_t>(options_.audit_delay_s * 1e6);
  pending_ = std::move(p);
}

void SonarLocalizer::FinishAudit() {
  const RivalAuditResult result = pending_->result.get();
  const PendingAudit p = std::move(*pending_);
  pending_.reset();
  // Lost since it started: the filter forgot that place; a confirmation is asked anew.
  if (p.epoch == epoch_) ApplyAudit(result, p);
}

void SonarLocalizer::ApplyAudit(const RivalAuditResult& result, const PendingAudit& audit) {
  const bool confirming = audit.kind == AuditKind::kConfirm;
  last_audit_ = result;
  if (confirming) need_confirm_ = false;
  if (!result.valid) return;
  ++audit_counts_.audits;
  const double margin = result.margin();
  const bool recent = audit.kind == AuditKind::kSuspicion || audit.kind == AuditKind::kSecondOpinion;
  const double doubt_above = confirming ? -options_.audit_confirm_margin
                             : recent   ? options_.audit_suspicion_margin
                                        : options_.audit_switch_margin;
  if (audit.kind == AuditKind::kPeriodic && margin > doubt_above && margin < options_.audit_second_opinion_below) {
    second_opinion_since_m_ = audit.start_travel_m;  // in doubt until the newer readings judge
    second_opinion_utime_ = now_utime_;
    first_rival_ = *result.rival;
    first_rival_odom_ = audit.odom;
    ++audit_counts_.second_opinions;
    return;
  }
  // The second opinion must name the first one's place (moved with the robot since): a
  // different look-alike each time is chance, not a place.
  const bool same_rival = audit.kind != AuditKind::kSecondOpinion || !result.rival ||
                          SamePlace(first_rival_ * geometry::Between(first_rival_odom_, audit.odom), *result.rival);
  if (margin <= doubt_above || !same_rival) {
    audit_counts_.confirmed += confirming;
    // Cleared: the misfit is judged, the sum starts over (a doubt is not raised again by
    // what came in while the audit ran).
    if (audit.kind == AuditKind::kSuspicion) ClearSuspicion();
    audit_counts_.second_opinion_cleared += audit.kind == AuditKind::kSecondOpinion;
    return;
  }
  switch (audit.kind) {
    case AuditKind::kConfirm: ++audit_counts_.rejected; break;
    case AuditKind::kPeriodic: ++audit_counts_.switched; break;
    case AuditKind::kSuspicion: ++audit_counts_.suspicion_switched; break;
    case AuditKind::kSecondOpinion: ++audit_counts_.switched; break;
  }
  // A rival that fits better gets particles; one that fits about as well only delays the
  // localization (particles there could make a right filter jump to the twin). The robot
  // moved since the audit's pose: the rival moves with it.
  if (margin > 0.0) {
    const geometry::Pose2 rival = *result.rival * geometry::Between(audit.odom, odom_pose_);
    mcl_.AddHypothesis(rival, Eigen::Vector3d(0.1, 0.1, 0.05), options_.audit_hypothesis_particles);
  }
  mcl_.Unconfirm();
  // The readings before the misfit are of the place the robot was taken from.
  if (recent) audit_ = audit_.Since(audit_.travel_m() - audit.since_travel_m);
}

bool SonarLocalizer::SamePlace(const geometry::Pose2& a, const geometry::Pose2& b) const {
  return (a.translation() - b.translation()).norm() <= options_.audit_options.rival_min_distance_m &&
         std::abs(geometry::NormalizeAngle(a.theta - b.theta)) <= options_.audit_options.rival_min_angle_rad;
}

bool SonarLocalizer::in_doubt() const {
  return options_.audit_suspicion_doubts &&
         (suspicious_ || second_opinion_since_m_ >= 0.0 ||
          (pending_ && pending_->epoch == epoch_ &&
           (pending_->kind == AuditKind::kSuspicion || pending_->kind == AuditKind::kSecondOpinion)));
}

MclEstimate SonarLocalizer::estimate() const {
  MclEstimate e = mcl_.estimate();
  if ((need_confirm_ || in_doubt()) && e.state == MclState::kLocalized) e.state = MclState::kConverging;
  return e;
}

}  // namespace sonarfleet::localization
