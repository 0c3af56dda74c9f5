#pragma once
// SE(2) rigid transforms on Eigen. A Pose2 maps points of its child frame into its
// parent frame: p_parent = T * p_child.
#include <Eigen/Core>
#include <cmath>

namespace sonarfleet::geometry {

// Wraps an angle into [-pi, pi).
double NormalizeAngle(double angle_rad);

struct Pose2 {
  double x = 0.0;      // m
  double y = 0.0;      // m
  double theta = 0.0;  // rad, counter-clockwise from +x

  Pose2() = default;
  Pose2(double x_m, double y_m, double theta_rad) : x(x_m), y(y_m), theta(theta_rad) {}

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const;
  Eigen::Matrix3d ToMatrix() const;
  static Pose2 FromMatrix(const Eigen::Matrix3d& m);
  Eigen::Vector3d ToVector() const { return {x, y, theta}; }
  static Pose2 FromVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

  Pose2 Inverse() const;
  Pose2 operator*(const Pose2& other) const;
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const;
  bool IsFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }
};

// Relative motion from a to b expressed in a's frame: a.Inverse() * b.
Pose2 Between(const Pose2& a, const Pose2& b);

// Lie-group exponential and logarithm of SE(2) (tangent = [v_x, v_y, omega]).
Pose2 Exp(const Eigen::Vector3d& xi);
Eigen::Vector3d Log(const Pose2& pose);

// Linear interpolation on the group: t = 0 gives a, t = 1 gives b.
Pose2 Interpolate(const Pose2& a, const Pose2& b, double t);

// Adjoint of a pose, used to move covariances between frames.
Eigen::Matrix3d Adjoint(const Pose2& pose);

}  // namespace sonarfleet::geometry
