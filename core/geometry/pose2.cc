#include "core/geometry/pose2.h"

namespace sonarfleet::geometry {

double NormalizeAngle(double a) {
  if (a >= -M_PI && a < M_PI) return a;  // already normal: keep it bit-exact
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  a -= M_PI;
  // fmod of a value just below -pi plus 2 pi can round up to exactly pi.
  return a >= M_PI ? a - 2.0 * M_PI : a;
}

Eigen::Matrix2d Pose2::rotation() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Eigen::Matrix3d Pose2::ToMatrix() const {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = rotation();
  m(0, 2) = x;
  m(1, 2) = y;
  return m;
}

Pose2 Pose2::FromMatrix(const Eigen::Matrix3d& m) {
  return {m(0, 2), m(1, 2), std::atan2(m(1, 0), m(0, 0))};
}

Pose2 Pose2::Inverse() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {-c * x - s * y, s * x - c * y, NormalizeAngle(-theta)};
}

Pose2 Pose2::operator*(const Pose2& o) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, NormalizeAngle(theta + o.theta)};
}

Eigen::Vector2d Pose2::operator*(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

Pose2 Between(const Pose2& a, const Pose2& b) { return a.Inverse() * b; }

namespace {
// V(omega) terms of the SE(2) exponential, with Taylor expansions near zero.
void ExpCoefficients(double w, double* a, double* b) {
  if (std::abs(w) < 1e-9) {
    *a = 1.0 - w * w / 6.0;  // sin(w)/w
    *b = w / 2.0;            // (1-cos(w))/w
  } else {
    *a = std::sin(w) / w;
    // 1 - cos(w) = 2 sin^2(w/2) without the cancellation that loses small w.
    const double h = std::sin(0.5 * w);
    *b = 2.0 * h * h / w;
  }
}
}  // namespace

Pose2 Exp(const Eigen::Vector3d& xi) {
  double a, b;
  ExpCoefficients(xi.z(), &a, &b);
  return {a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y(), NormalizeAngle(xi.z())};
}

Eigen::Vector3d Log(const Pose2& p) {
  double a, b;
  ExpCoefficients(p.theta, &a, &b);
  // Inverse of [[a, -b], [b, a]].
  const double det = a * a + b * b;
  return {(a * p.x + b * p.y) / det, (-b * p.x + a * p.y) / det, p.theta};
}

Pose2 Interpolate(const Pose2& a, const Pose2& b, double t) {
  return a * Exp(t * Log(Between(a, b)));
}

Eigen::Matrix3d Adjoint(const Pose2& p) {
  Eigen::Matrix3d adj = Eigen::Matrix3d::Identity();
  adj.topLeftCorner<2, 2>() = p.rotation();
  adj(0, 2) = p.y;
  adj(1, 2) = -p.x;
  return adj;
}

}  // namespace sonarfleet::geometry
