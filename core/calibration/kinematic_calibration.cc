#include "core/calibration/kinematic_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sonarfleet::calibration {

namespace {

// One reference segment: the wheel rotations of every encoder step inside it and the
// reference motion from its start to its end (in the start frame).
struct Segment {
  std::vector<Eigen::Vector2d> dphi;  // rad, (left, right) per step
  geometry::Pose2 reference;          // end relative to start
  double reference_dtheta = 0.0;      // rad, unwrapped (may exceed pi)
  // Every reference sample of the segment: its pose (heading unwrapped from the first)
  // and how many encoder steps lead up to it.
  std::vector<geometry::Pose2> samples;
  std::vector<size_t> steps_to_sample;
};

// Dead-reckoned poses (heading unwrapped) at every reference sample of the segment,
// relative to its start, for x = (r_left, r_right, baseline).
std::vector<geometry::Pose2> DeadReckon(const Segment& s, const Eigen::Vector3d& x) {
  kinematics::DiffDriveParams p;
  p.wheel_radius_left_m = x[0];
  p.wheel_radius_right_m = x[1];
  p.baseline_m = x[2];
  std::vector<geometry::Pose2> out;
  geometry::Pose2 pose;
  double theta = 0.0;
  size_t step = 0;
  for (size_t k = 0; k < s.samples.size(); ++k) {
    for (; step < s.steps_to_sample[k]; ++step) {
      const Eigen::Vector2d& d = s.dphi[step];
      pose = kinematics::IntegrateWheels(pose, p, d[0], d[1]);
      theta += (x[1] * d[1] - x[0] * d[0]) / x[2];
    }
    out.emplace_back(pose.x, pose.y, theta);
  }
  return out;
}

std::string Fmt(const char* f, double a, double b) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

}  // namespace

Result<KinematicCalibration> CalibrateKinematics(const std::vector<geometry::StampedPose>& reference,
                                                 const std::vector<EncoderSample>& encoders,
                                                 const kinematics::DiffDriveParams& nominal,
                                                 const KinematicCalibrationOptions& o) {
  using R = Result<KinematicCalibration>;
  KinematicCalibration out;
  const int tpr = nominal.ticks_per_revolution;
  if (tpr <= 0) return R::Failure("ticks_per_revolution must be positive");
  const double rad_per_tick = 2.0 * M_PI / tpr;
  const auto gap_us = static_cast<int64_t>(o.max_encoder_gap_s * 1e6);
  const auto segment_us = static_cast<int64_t>(o.segment_s * 1e6);

  // 1. Cut the reference into segments and collect the encoder steps inside each one.
  std::vector<Segment> segments;
  size_t k0 = 0;
  while (k0 + 1 < reference.size()) {
    size_t k1 = k0 + 1;
    while (k1 + 1 < reference.size() && reference[k1].utime - reference[k0].utime < segment_us) ++k1;
    const int64_t t0 = reference[k0].utime;
    const int64_t t1 = reference[k1].utime;
    const geometry::Pose2 rel = geometry::Between(reference[k0].pose, reference[k1].pose);
    const size_t start = k0;
    k0 = k1;
    if (t1 - t0 < segment_us / 2) continue;  // the last, short piece
    if (!rel.IsFinite()) {
      ++out.num_rejected_gap;
      continue;
    }
    if (std::hypot(rel.x, rel.y) < o.min_translation_m && std::abs(rel.theta) < o.min_rotation_rad) {  // still
      ++out.num_rejected_still;
      continue;
    }
    Segment s;
    s.reference = rel;
    geometry::Pose2 unwrapped = reference[start].pose;
    s.samples.push_back(unwrapped);
    s.steps_to_sample.push_back(0);
    for (size_t k = start; k < k1; ++k) {
      const double d = geometry::NormalizeAngle(reference[k + 1].pose.theta - reference[k].pose.theta);
      s.reference_dtheta += d;
      unwrapped = geometry::Pose2(reference[k + 1].pose.x, reference[k + 1].pose.y, unwrapped.theta + d);
      s.samples.push_back(unwrapped);
    }
    size_t next_sample = 1;
    std::optional<Eigen::Vector2d> prev = InterpolateTicks(encoders, t0, gap_us);
    bool ok = prev.has_value();
    auto it = std::upper_bound(encoders.begin(), encoders.end(), t0,
                               [](int64_t u, const EncoderSample& e) { return u < e.utime; });
    // Closes the step at the next reference sample (ticks interpolated there).
    auto close_at_sample = [&]() {
      const auto at = InterpolateTicks(encoders, reference[start + next_sample].utime, gap_us);
      if (!at) return false;
      s.dphi.push_back((*at - *prev) * rad_per_tick);
      prev = *at;
      s.steps_to_sample.push_back(s.dphi.size());
      ++next_sample;
      return true;
    };
    for (; ok && it != encoders.end() && it->utime < t1; ++it) {
      while (ok && next_sample < k1 - start && reference[start + next_sample].utime < it->utime) {
        ok = close_at_sample();
      }
      if (!ok) break;
      const Eigen::Vector2d now(it->left_ticks, it->right_ticks);
      s.dphi.push_back((now - *prev) * rad_per_tick);
      prev = now;
    }
    while (ok && next_sample < k1 - start) ok = close_at_sample();
    const std::optional<Eigen::Vector2d> last = ok ? InterpolateTicks(encoders, t1, gap_us) : std::nullopt;
    if (!last) {
      ++out.num_rejected_gap;
      continue;
    }
    s.dphi.push_back((*last - *prev) * rad_per_tick);
    s.steps_to_sample.push_back(s.dphi.size());
    segments.push_back(std::move(s));
  }

  // 2. Linear start (Antonelli et al. 2005). Heading: dtheta = c_l * sum(dphi_l) +
  //    c_r * sum(dphi_r) with c_l = -r_l / b, c_r = r_r / b, exactly.
  auto solve = [&](std::vector<bool> use, Eigen::Vector3d* x) -> bool {
    std::vector<Eigen::RowVector2d> rows;
    std::vector<double> rhs;
    for (size_t i = 0; i < segments.size(); ++i) {
      if (!use[i]) continue;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (const auto& d : segments[i].dphi) sum += d;
      rows.push_back(sum.transpose());
      rhs.push_back(segments[i].reference_dtheta);
    }
    if (rows.size() < 3) return false;
    Eigen::MatrixXd A(rows.size(), 2);
    Eigen::VectorXd y(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      A.row(i) = rows[i];
      y[i] = rhs[i];
    }
    const Eigen::Vector2d c = A.colPivHouseholderQr().solve(y);
    // Translation: with the headings known from c, the displacement is linear in the
    // radii: dp = r_l * sum(dphi_l / 2 * u(theta_j)) + r_r * sum(dphi_r / 2 * u(theta_j)).
    std::vector<Eigen::Matrix2d> blocks;
    std::vector<Eigen::Vector2d> targets;
    for (size_t i = 0; i < segments.size(); ++i) {
      if (!use[i]) continue;
      Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
      double theta = 0.0;
      for (const auto& d : segments[i].dphi) {
        const double dth = c[0] * d[0] + c[1] * d[1];
        const Eigen::Vector2d u(std::cos(theta + 0.5 * dth), std::sin(theta + 0.5 * dth));
        m.col(0) += 0.5 * d[0] * u;
        m.col(1) += 0.5 * d[1] * u;
        theta += dth;
      }
      blocks.push_back(m);
      targets.push_back(segments[i].reference.translation());
    }
    Eigen::MatrixXd B(2 * blocks.size(), 2);
    Eigen::VectorXd z(2 * blocks.size());
    for (size_t i = 0; i < blocks.size(); ++i) {
      B.block<2, 2>(2 * i, 0) = blocks[i];
      z.segment<2>(2 * i) = targets[i];
    }
    const Eigen::Vector2d r = B.colPivHouseholderQr().solve(z);
    // b from c_r * b = r_r and -c_l * b = r_l, in the least-squares sense.
    const double b = (c[1] * r[1] - c[0] * r[0]) / (c[0] * c[0] + c[1] * c[1]);
    *x = {r[0], r[1], b};
    return x->allFinite() && r[0] > 0 && r[1] > 0 && b > 0;
  };

  std::vector<bool> use(segments.size(), true);
  for (const Segment& s : segments) {
    out.total_rotation_rad += std::abs(s.reference_dtheta);
    out.total_translation_m += s.reference.translation().norm();
  }
  if (static_cast<int>(segments.size()) < o.min_segments) {
    return R::Failure("only " + std::to_string(segments.size()) + " segments with motion (" +
                      std::to_string(out.num_rejected_still) + " without, " + std::to_string(out.num_rejected_gap) +
                      " with gaps); need " + std::to_string(o.min_segments));
  }
  if (out.total_rotation_rad < o.min_total_rotation_rad) {
    return R::Failure(Fmt("no turning in the data (%.2f rad in total, need %.1f): the baseline cannot be told "
                          "apart from the wheel radii", out.total_rotation_rad, o.min_total_rotation_rad));
  }
  if (out.total_translation_m < o.min_total_translation_m) {
    return R::Failure(Fmt("too little driving in the data (%.2f m in total, need %.1f): the wheel radii cannot "
                          "be told apart from the baseline", out.total_translation_m, o.min_total_translation_m));
  }
  Eigen::Vector3d x;
  if (!solve(use, &x)) return R::Failure("the linear kinematic fit failed (degenerate motion)");

  // 3. Gauss-Newton on (r_l, r_r, b) plus each segment's unknown start pose: every
  //    reference sample of a segment is compared with the start pose composed with the
  //    dead reckoning up to it, so the (white) reference noise of every sample enters once
  //    and the covariance is that of an ordinary weighted least-squares fit. Position and
  //    heading residuals are weighted by variances estimated from the residuals.
  std::vector<geometry::Pose2> starts;
  for (const Segment& s : segments) starts.push_back(s.samples[0]);
  double var_p = 1e-4, var_th = 1e-4;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  auto residuals = [&](size_t i, const Eigen::Vector3d& params, const geometry::Pose2& start) {
    const std::vector<geometry::Pose2> dr = DeadReckon(segments[i], params);
    Eigen::VectorXd e(3 * dr.size());
    for (size_t k = 0; k < dr.size(); ++k) {
      const Eigen::Vector2d p = start.translation() + start.rotation() * dr[k].translation();
      e.segment<2>(3 * k) = p - segments[i].samples[k].translation();
      e[3 * k + 2] = start.theta + dr[k].theta - segments[i].samples[k].theta;
    }
    return e;
  };
  auto estimate_variances = [&]() {
    double sp = 0.0, st = 0.0;
    long n = 0, used = 0;
    for (size_t i = 0; i < segments.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::VectorXd e = residuals(i, x, starts[i]);
      for (long k = 0; k < e.size() / 3; ++k) {
        sp += e.segment<2>(3 * k).squaredNorm();
        st += e[3 * k + 2] * e[3 * k + 2];
      }
      n += e.size() / 3;
      ++used;
    }
    const double dof = std::max(1.0, double(n) - double(3 * used + 3) / 3.0);
    var_p = std::max(sp / (2.0 * dof), 1e-12);
    var_th = std::max(st / dof, 1e-14);
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (int it = 0; it < o.iterations; ++it) {
      estimate_variances();
      const int m = 3 + 3 * static_cast<int>(segments.size());
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, m);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(m);
      for (size_t i = 0; i < segments.size(); ++i) {
        const int si = 3 + 3 * static_cast<int>(i);
        if (!use[i]) {
          h.block<3, 3>(si, si).setIdentity();  // keeps the unused start fixed
          continue;
        }
        const Eigen::VectorXd e = residuals(i, x, starts[i]);
        Eigen::MatrixXd j(e.size(), 6);
        for (int k = 0; k < 3; ++k) {
          const double step = 1e-6 * x[k];
          Eigen::Vector3d xp = x, xm = x;
          xp[k] += step;
          xm[k] -= step;
          j.col(k) = (residuals(i, xp, starts[i]) - residuals(i, xm, starts[i])) / (2.0 * step);
        }
        const std::vector<geometry::Pose2> dr = DeadReckon(segments[i], x);
        const double c = std::cos(starts[i].theta), s = std::sin(starts[i].theta);
        for (size_t k = 0; k < dr.size(); ++k) {
          j.block<3, 3>(3 * k, 3) << 1, 0, -s * dr[k].x - c * dr[k].y, 0, 1, c * dr[k].x - s * dr[k].y, 0, 0, 1;
        }
        Eigen::VectorXd w(e.size());
        for (long k = 0; k < e.size() / 3; ++k) w.segment<3>(3 * k) << 1.0 / var_p, 1.0 / var_p, 1.0 / var_th;
        const Eigen::MatrixXd jtw = j.transpose() * w.asDiagonal();
        const Eigen::MatrixXd hh = jtw * j;
        const Eigen::VectorXd gg = jtw * e;
        h.block<3, 3>(0, 0) += hh.block<3, 3>(0, 0);
        h.block<3, 3>(0, si) += hh.block<3, 3>(0, 3);
        h.block<3, 3>(si, 0) += hh.block<3, 3>(3, 0);
        h.block<3, 3>(si, si) += hh.block<3, 3>(3, 3);
        g.segment<3>(0) += gg.segment<3>(0);
        g.segment<3>(si) += gg.segment<3>(3);
      }
      const Eigen::VectorXd dx = h.ldlt().solve(-g);
      if (!dx.allFinite()) return R::Failure("the kinematic normal equations are singular");
      x += dx.head<3>();
      for (size_t i = 0; i < segments.size(); ++i) {
        const Eigen::Vector3d d = dx.segment<3>(3 + 3 * i);
        starts[i] = geometry::Pose2(starts[i].x + d[0], starts[i].y + d[1], starts[i].theta + d[2]);
      }
      cov = h.inverse().topLeftCorner<3, 3>();
      if (dx.head<3>().norm() < 1e-10) break;
    }
    if (pass == 0) {
      // Drop segments whose residuals are far beyond the others (a bump, a slipping wheel,
      // a bad match in the reference).
      estimate_variances();
      for (size_t i = 0; i < segments.size(); ++i) {
        const Eigen::VectorXd e = residuals(i, x, starts[i]);
        double m2 = 0.0;
        for (long k = 0; k < e.size() / 3; ++k) {
          m2 += e.segment<2>(3 * k).squaredNorm() / var_p + e[3 * k + 2] * e[3 * k + 2] / var_th;
        }
        m2 /= double(e.size() / 3);
        if (m2 > 3.0 + o.outlier_sigmas * std::sqrt(6.0 / double(e.size() / 3))) {
          use[i] = false;
          ++out.num_rejected_outlier;
        }
      }
    }
  }
  estimate_variances();
  out.params = nominal;
  out.params.wheel_radius_left_m = x[0];
  out.params.wheel_radius_right_m = x[1];
  out.params.baseline_m = x[2];
  out.covariance = cov;
  if (!out.covariance.allFinite() || out.covariance.diagonal().minCoeff() <= 0.0) {
    return R::Failure("the kinematic parameters are not observable from this motion (singular information)");
  }
  out.std_wheel_radius_left_m = std::sqrt(out.covariance(0, 0));
  out.std_wheel_radius_right_m = std::sqrt(out.covariance(1, 1));
  out.std_baseline_m = std::sqrt(out.covariance(2, 2));
  out.num_segments = static_cast<int>(std::count(use.begin(), use.end(), true));
  out.residual_rms_m = std::sqrt(2.0 * var_p);  // per reference sample
  out.residual_rms_rad = std::sqrt(var_th);
  return out;
}

}  // namespace sonarfleet::calibration
