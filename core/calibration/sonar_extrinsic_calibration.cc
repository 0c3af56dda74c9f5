#include "core/calibration/sonar_extrinsic_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sonarfleet::calibration {

namespace {

std::string Fmt(const char* f, int i, double a = 0.0, double b = 0.0) {
  char buf[400];
  std::snprintf(buf, sizeof(buf), f, i, a, b);
  return buf;
}


// The echo geometry; with `check` false it is computed even where no echo would be
// heard (frozen associations near the visibility limits).
std::optional<EchoPrediction> Echo(const geometry::Pose2& sonar, const Line2& line, const SonarCalibrationOptions& o,
                                   bool check) {
  const double distance = line.offset_m - line.normal.dot(sonar.translation());
  if (check && distance <= 0.0) return std::nullopt;  // the sonar is not on the robot's side
  // beta: direction of the wall's normal (from the sonar to the wall) seen from the axis.
  const double beta = geometry::NormalizeAngle(std::atan2(line.normal.y(), line.normal.x()) - sonar.theta);
  const double limit = o.half_angle_rad + o.critical_angle_rad - o.grazing_margin_rad;
  if (check && std::abs(beta) > limit) return std::nullopt;
  EchoPrediction e;
  e.ray_offset_rad = std::clamp(beta, -o.half_angle_rad, o.half_angle_rad);
  e.edge = std::abs(beta) > o.half_angle_rad;
  e.range_m = distance / std::cos(beta - e.ray_offset_rad);
  if (!check) return e;
  // Where the echo comes from must be on (or near) the part of the wall the laser saw.
  const double ray = sonar.theta + e.ray_offset_rad;
  const Eigen::Vector2d hit = sonar.translation() + e.range_m * Eigen::Vector2d(std::cos(ray), std::sin(ray));
  const Eigen::Vector2d dir = line.b - line.a;
  const double len = dir.norm();
  if (len > 1e-9) {
    const double s = (hit - line.a).dot(dir) / len;
    if (s < -o.line_extension_m || s > len + o.line_extension_m) return std::nullopt;
  }
  return e;
}

}  // namespace

std::optional<EchoPrediction> PredictEcho(const geometry::Pose2& sonar, const Line2& line,
                                          const SonarCalibrationOptions& o) {
  return Echo(sonar, line, o, true);
}

Result<SonarCalibration> CalibrateSonar(int index, const std::vector<SonarObservation>& observations,
                                        const geometry::Pose2& guess, const SonarCalibrationOptions& o) {
  using R = Result<SonarCalibration>;
  std::vector<const SonarObservation*> obs;
  for (const SonarObservation& ob : observations) {
    if (ob.sonar_index == index && std::isfinite(ob.range_m) && ob.range_m > 0.0) obs.push_back(&ob);
  }
  SonarCalibration out;
  out.index = index;
  out.num_observations = static_cast<int>(obs.size());
  if (obs.empty()) return R::Failure(Fmt("sonar %d: no readings", index));

  geometry::Pose2 x = guess;
  double scale = o.initial_scale_m;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double chi2 = 0.0;
  bool converged = false;
  // Once the kernel is at its final scale and the steps are small, the associations and
  // the inlier set are frozen: a reading hopping across the gate could otherwise keep
  // the solution cycling by a fraction of a millimetre.
  struct Association {
    const Line2* line = nullptr;
    bool inlier = false;
  };
  std::vector<Association> frozen;
  int annealed_iterations = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    h.setZero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    out.num_associated = out.num_inliers = out.num_edge = 0;
    chi2 = 0.0;
    double sum_e2 = 0.0;
    const bool freeze = !frozen.empty();
    std::vector<Association> now(obs.size());
    for (size_t k = 0; k < obs.size(); ++k) {
      const SonarObservation* ob = obs[k];
      // Association: the line the cone points at is the one whose echo would be heard
      // first, i.e. the nearest predicted echo.
      const Line2* line = nullptr;
      EchoPrediction best;
      if (freeze) {
        if (!frozen[k].inlier) continue;
        line = frozen[k].line;
        best = *Echo(x, *line, o, false);
      } else {
        for (const Line2& l : ob->lines) {
          const auto p = PredictEcho(x, l, o);
          if (p && (line == nullptr || p->range_m < best.range_m)) {
            line = &l;
            best = *p;
          }
        }
      }
      if (line == nullptr) continue;
      now[k].line = line;
      ++out.num_associated;
      // Seed 000 eq. (1): p is the echo point in the sonar frame.
      const Eigen::Vector2d p = ob->range_m * Eigen::Vector2d(std::cos(best.ray_offset_rad), std::sin(best.ray_offset_rad));
      const Eigen::Matrix2d rot = x.rotation();
      const double e = line->normal.dot(x * p) - line->offset_m;
      const double sigma_range = o.range_noise_std_m + o.range_noise_std_per_m * ob->range_m;
      const double sigma = std::sqrt(sigma_range * sigma_range + line->std_m * line->std_m);
      const double c = std::max(scale, o.cauchy_sigmas * sigma);
      if (!freeze && std::abs(e) > o.gate_scales * c) continue;
      now[k].inlier = true;
      ++out.num_inliers;
      if (best.edge) ++out.num_edge;
      // Eq. (8) for the perturbation X <- X (+) dx (dx in the sonar frame): the
      // translation part n^T R, the rotation part n^T R [p]_x.
      Eigen::Vector3d j;
      j.head<2>() = rot.transpose() * line->normal;
      j[2] = line->normal.dot(rot * Eigen::Vector2d(-p.y(), p.x()));
      const double w = 1.0 / (1.0 + (e / c) * (e / c));  // Cauchy weight (IRLS)
      const double info = w / (sigma * sigma);
      h += info * j * j.transpose();  // eq. (4)
      b += info * j * e;              // eq. (5)
      chi2 += e * e / (sigma * sigma);
      sum_e2 += e * e;
    }
    out.iterations = it + 1;
    if (out.num_inliers < o.min_readings) break;
    out.rms_error_m = std::sqrt(sum_e2 / out.num_inliers);
    // Eq. (7), a little damping so that a direction the data do not fix stays put
    // instead of running away; the observability check below reports it.
    Eigen::Matrix3d hd = h;
    hd.diagonal() += 1e-9 * Eigen::Vector3d::Ones() * std::max(1.0, h.trace());
    Eigen::Vector3d dx = hd.ldlt().solve(-b);
    if (!dx.allFinite()) return R::Failure(Fmt("sonar %d: singular normal equations", index));
    // Trust region: far from the solution the associations are partly wrong, so no step
    // may move the sonar more than a few cm or degrees at once.
    const double shrink = std::min({1.0, o.max_step_m / std::max(1e-12, dx.head<2>().norm()),
                                    o.max_step_rad / std::max(1e-12, std::abs(dx[2]))});
    dx *= shrink;
    x = x * geometry::Pose2(dx[0], dx[1], dx[2]);  // X <- X (+) dx
    x.theta = geometry::NormalizeAngle(x.theta);
    const double final_scale = o.cauchy_sigmas * o.range_noise_std_m;  // below it the noise model rules
    const bool annealed = scale <= final_scale + 1e-12;
    scale = std::max(final_scale, scale * 0.6);
    if (annealed && dx.head<2>().norm() < o.converged_step && std::abs(dx[2]) < o.converged_step) {
      converged = true;
      break;
    }
    if (annealed) ++annealed_iterations;
    if (!freeze && annealed && (annealed_iterations >= 10 || dx.norm() < 1e-3)) frozen = now;
    if ((x.translation() - guess.translation()).norm() > 1.0) {
      return R::Failure(Fmt("sonar %d: diverged (more than 1 m from the guess after %.0f iterations)", index, it + 1));
    }
  }
  if (out.num_associated < o.min_readings) {
    return R::Failure(Fmt("sonar %d: no wall seen: only %.0f of %.0f readings point at a laser line", index,
                          out.num_associated, out.num_observations) +
                      "; need " + std::to_string(o.min_readings));
  }
  if (out.num_inliers < o.min_readings) {
    return R::Failure(Fmt("sonar %d: only %.0f readings agree with the laser lines (%.0f associated)", index,
                          out.num_inliers, out.num_associated));
  }
  if (!converged) return R::Failure(Fmt("sonar %d: no convergence in %.0f iterations", index, o.max_iterations));

  // Covariance in the sonar frame, inflated when the residuals are larger than the noise
  // model says, then rotated into the base frame.
  const Eigen::Matrix3d local = h.inverse() * std::max(1.0, chi2 / std::max(1, out.num_inliers - 3));
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = x.rotation();
  out.covariance = m * local * m.transpose();
  out.pose = x;
  if (!out.covariance.allFinite() || out.covariance.diagonal().minCoeff() < 0.0) {
    return R::Failure(Fmt("sonar %d: singular information: the data do not constrain the pose", index));
  }
  out.std_x_m = std::sqrt(out.covariance(0, 0));
  out.std_y_m = std::sqrt(out.covariance(1, 1));
  out.std_theta_rad = std::sqrt(out.covariance(2, 2));
  if (out.std_theta_rad > o.max_std_theta_rad) {
    return R::Failure(Fmt("sonar %d: the axis direction is not constrained (std %.2f deg, %.0f echoes along the cone's "
                          "edges): no wall passed the cone's edges; turn the robot in place near a wall",
                          index, out.std_theta_rad * 180.0 / M_PI, out.num_edge));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(local.topLeftCorner<2, 2>());
  if (std::sqrt(es.eigenvalues()[1]) > o.max_std_position_m) {
    const Eigen::Vector2d along = x.rotation() * es.eigenvectors().col(1);
    return R::Failure(Fmt("sonar %d: the position is not constrained along (%.2f, %.2f) of the base frame: all "
                          "readings from one wall direction; turn the robot so it sees walls at other angles",
                          index, along.x(), along.y()));
  }
  return out;
}

}  // namespace sonarfleet::calibration
