#pragma once
// Everything the software knows about one kind of robot: footprint, kinematics,
// limits, sonar ring and optional laser. Read from config/robots/NAME.yaml by the
// simulator, the agent and the calibration rig alike.
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"
#include "core/kinematics/diff_drive.h"
#include "core/kinematics/velocity_limits.h"
#include "core/sensors/laser_model.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::robot {

struct SonarMount {
  int index = 0;
  geometry::Pose2 pose;  // sensor frame in the base frame (x along the cone's axis)
  int group = 0;         // firing group: sonars of one group fire together
};

struct SonarRing {
  sensors::SonarModelOptions model;
  double group_period_s = 0.025;        // time between two successive groups firing
  double crosstalk_probability = 0.0;   // a sonar hears a same-group neighbour's echo
  std::vector<SonarMount> mounts;
  int num_groups() const;
};

struct LaserMount {
  std::string preset;  // "urg-04lx" or "rplidar"
  geometry::Pose2 pose;  // laser frame in the base frame
  sensors::LaserModelOptions model;
};

struct RobotModel {
  std::string name;
  double radius_m = 0.15;  // circular footprint
  kinematics::DiffDriveParams kinematics;
  kinematics::MotionLimits limits;
  double slip_std_fraction = 0.02;  // per-wheel multiplicative speed noise (std)
  SonarRing sonar;
  std::optional<LaserMount> laser;
};

// Per-robot difference between the nominal model and the simulated truth, so
// calibration has something to find.
struct TrueOffsets {
  double wheel_radius_left_pct = 0.0;
  double wheel_radius_right_pct = 0.0;
  double baseline_pct = 0.0;
  struct Sonar {
    int index = 0;
    geometry::Pose2 delta;  // composed onto the nominal mount: true = nominal * delta
  };
  std::vector<Sonar> sonars;
};

// The robot as it really is: nominal parameters with the offsets applied. Returns an
// error naming the sonar index when an offset refers to a sonar that does not exist.
Result<RobotModel> ApplyOffsets(const RobotModel& nominal, const TrueOffsets& offsets);

}  // namespace sonarfleet::robot
