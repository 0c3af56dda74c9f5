#pragma once
// Other robots whose places are known (a fleet's robots report theirs): an echo off one of
// them is no evidence that the map is wrong here. Without this, robots queueing 1-2 m
// apart count each other's bodies as "echo far short of the map" (MclOptions::
// evidence_shorter) and doubt right places.
#include <vector>

#include <Eigen/Core>

#include "core/geometry/pose2.h"

namespace sonarfleet::localization {

struct KnownRobot {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // map frame, m: centre of the footprint
  double radius_m = 0.15;                              // circular footprint
};

// Whether a sonar at `sensor` (map frame, x along the cone's axis) with the cone's
// half-angle may have heard `range_m` off one of `robots`: the footprint is inside the
// cone and its near side within `tolerance_m` of the range (or the range ends inside it).
bool EchoFromKnownRobot(const geometry::Pose2& sensor, double half_angle_rad, double range_m,
                        const std::vector<KnownRobot>& robots, double tolerance_m);

}  // namespace sonarfleet::localization
