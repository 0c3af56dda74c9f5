#include "calibration-rig/node/online_rig_node.h"

#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::rig {

namespace {

namespace ch = bridge::channels;
using calibration::ManoeuvreStep;
constexpr double kDeg = M_PI / 180.0;
constexpr double kLookShare = 0.05;  // of the progress bar: looking for the room

const char* kSideNames[4] = {"+x", "+y", "-x", "-y"};

std::vector<ManoeuvreStep> LookSteps() {
  return {ManoeuvreStep{ManoeuvreStep::Kind::kPause, 0.0, Eigen::Vector2d::Zero(), 1.0},
          ManoeuvreStep{ManoeuvreStep::Kind::kTurn, 2 * M_PI, Eigen::Vector2d::Zero(), 0.0}};
}

}  // namespace

const char* PhaseName(OnlineRigNode::Phase phase) {
  switch (phase) {
    case OnlineRigNode::Phase::kWaiting: return "waiting for the robot";
    case OnlineRigNode::Phase::kLooking: return "looking for the walls";
    case OnlineRigNode::Phase::kExploring: return "driving towards an unseen wall";
    case OnlineRigNode::Phase::kManoeuvre: return "calibration manoeuvre";
    case OnlineRigNode::Phase::kSurvey: return "survey";
    case OnlineRigNode::Phase::kDone: return "done";
    case OnlineRigNode::Phase::kFailed: return "failed";
  }
  return "?";
}

OnlineRigNode::OnlineRigNode(lcm::LCM& lcm, const robot::RobotModel& model, const OnlineRigOptions& options,
                             lcm::LogFile* log, const grid::OccupancyGrid* floor_plan)
    : lcm_(lcm),
      model_(model),
      options_(options),
      log_(log),
      drive_channel_(ch::Drive(options.robot_id)),
      odometry_(model.kinematics),
      front_end_(options.slam) {
  odometry_.Reset(options_.start);
  if (options_.mode == OnlineRigOptions::Mode::kSurvey) {
    if (floor_plan == nullptr) {
      Fail("survey mode needs a floor plan to plan the covering route on");
    } else {
      navigator_.emplace(*floor_plan, model_, options_.navigator, options_.seed + 303);
      route_.emplace(*floor_plan, options_.route);
    }
  }
  lcm_.subscribe(ch::Odometry(options_.robot_id), &OnlineRigNode::OnOdometry, this);
  lcm_.subscribe(ch::Laser(options_.robot_id), &OnlineRigNode::OnLaser, this);
  lcm_.subscribe(ch::Sonar(options_.robot_id), &OnlineRigNode::OnSonar, this);
  lcm_.subscribe(ch::GroundTruth(options_.robot_id), &OnlineRigNode::OnRecordOnly, this);
  lcm_.subscribe(ch::kSimClock, &OnlineRigNode::OnClock, this);
}

void OnlineRigNode::Record(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (log_ == nullptr) return;
  lcm::LogEvent ev;
  ev.eventnum = 0;
  ev.timestamp = rbuf->recv_utime;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(rbuf->data_size);
  ev.data = rbuf->data;
  if (log_->writeEvent(&ev) != 0) rejected_.Increment("log_write_failed");
}

void OnlineRigNode::OnRecordOnly(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    Record(rbuf, channel);
  } catch (const std::exception&) {
    rejected_.Increment("exception");
  }
}

void OnlineRigNode::OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    Record(rbuf, channel);
    if (!navigator_) return;
    auto msg = bridge::Decode<sonar_scan_t>(rbuf, channel);
    auto scan = msg ? bridge::FromLcm(*msg) : Result<sensors::SonarScan>::Failure(msg.error());
    if (!scan || msg->robot_id != options_.robot_id) {
      rejected_.Increment(scan ? "robot_id_mismatch" : "malformed");
      return;
    }
    navigator_->OnSonar(*scan);  // the navigator's sonar avoidance
  } catch (const std::exception&) {
    rejected_.Increment("exception");
  }
}

void OnlineRigNode::OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    Record(rbuf, channel);
    auto msg = bridge::Decode<odometry_t>(rbuf, channel);
    auto odom = msg ? bridge::FromLcm(*msg) : Result<sensors::OdometryMeasurement>::Failure(msg.error());
    if (!odom || msg->robot_id != options_.robot_id) {
      rejected_.Increment(odom ? "robot_id_mismatch" : "malformed");
      return;
    }
    if (odom->ticks_per_revolution != model_.kinematics.ticks_per_revolution) {
      rejected_.Increment("ticks_per_revolution");
      if (!finished())
        Fail(channel + " has " + std::to_string(odom->ticks_per_revolution) + " ticks per revolution, model '" +
             model_.name + "' " + std::to_string(model_.kinematics.ticks_per_revolution));
      return;
    }
    if (have_odometry_ && odom->utime <= odom_latest_.utime) {
      rejected_.Increment("odometry_out_of_order");
      return;
    }
    // The nominal wheels dead reckoned from the ticks, in the map frame from the start.
    const geometry::Pose2 pose = odometry_.Update(odom->left_ticks, odom->right_ticks);
    odom_previous_ = have_odometry_ ? odom_latest_ : OdomSample{odom->utime, pose};
    odom_latest_ = {odom->utime, pose};
    have_odometry_ = true;
    measured_twist_ = {odom->v_mps, odom->omega_radps};
    if (navigator_) navigator_->OnOdometry(*odom);
    ProcessPendingScan(false);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "calibration-rig drive: %s: %s\n", channel.c_str(), e.what());
  }
}

void OnlineRigNode::OnLaser(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    Record(rbuf, channel);
    auto msg = bridge::Decode<laser_scan_t>(rbuf, channel);
    auto scan = msg ? bridge::FromLcm(*msg) : Result<sensors::LaserScan>::Failure(msg.error());
    if (!scan || msg->robot_id != options_.robot_id) {
      rejected_.Increment(scan ? "robot_id_mismatch" : "malformed");
      return;
    }
    if (pending_scan_) ProcessPendingScan(true);  // no later odometry came: use the latest
    pending_scan_ = std::move(*scan);
    ProcessPendingScan(false);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "calibration-rig drive: %s: %s\n", channel.c_str(), e.what());
  }
}

void OnlineRigNode::ProcessPendingScan(bool force) {
  if (!pending_scan_ || !have_odometry_) return;
  const sensors::LaserScan& scan = *pending_scan_;
  if (odom_latest_.utime < scan.utime && !force) return;  // wait for the odometry after it
  // The odometry at the scan's time, interpolated on SE(2) (as the offline reference does).
  geometry::Pose2 odom = odom_latest_.pose;
  if (odom_previous_.utime <= scan.utime && scan.utime < odom_latest_.utime) {
    const double t = double(scan.utime - odom_previous_.utime) / double(odom_latest_.utime - odom_previous_.utime);
    odom = geometry::Interpolate(odom_previous_.pose, odom_latest_.pose, t);
  }
  auto u = front_end_.AddScan(scan, odom);
  if (!u) {
    rejected_.Increment("scan_refused");
  } else {
    slam_pose_ = {u->pose.x, u->pose.y, geometry::NormalizeAngle(u->pose.theta)};
    slam_odometry_ = odom;
    have_slam_ = true;
    trajectory_.push_back({scan.utime, slam_pose_});
    if (phase_ == Phase::kLooking && front_end_.num_scans() % 3 == 0) {
      int dropped = 0;
      for (const auto& l : calibration::ExtractLines(front_end_.ScanPoints(scan, &dropped), {}))
        lines_.push_back(calibration::TransformLine(l, slam_pose_));
    }
  }
  pending_scan_.reset();
}

void OnlineRigNode::OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto clock = bridge::Decode<sim_clock_t>(rbuf, channel);
    if (!clock) {
      rejected_.Increment("malformed");
      return;
    }
    if (clock->utime > last_tick_utime_) {
      Tick(clock->utime);
    } else if (clock->utime == last_tick_utime_) {
      Publish(clock->utime);  // a resent tick: the same answer again
    }
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "calibration-rig drive: %s: %s\n", channel.c_str(), e.what());
  }
}

geometry::Pose2 OnlineRigNode::CurrentPose() const {
  if (!have_slam_) return odom_latest_.pose;
  const geometry::Pose2 p = slam_pose_ * geometry::Between(slam_odometry_, odom_latest_.pose);
  return {p.x, p.y, geometry::NormalizeAngle(p.theta)};
}

geometry::Pose2 OnlineRigNode::InRoomFrame(const geometry::Pose2& p) const {
  const double c = std::cos(axis_rad_), s = std::sin(axis_rad_);
  return {c * p.x + s * p.y, -s * p.x + c * p.y, geometry::NormalizeAngle(p.theta - axis_rad_)};
}

void OnlineRigNode::Fail(const std::string& why) {
  phase_ = Phase::kFailed;
  error_ = why;
  command_ = {};
}

void OnlineRigNode::StartLooking() {
  manoeuvre_.emplace(LookSteps(), options_.manoeuvre);
  phase_ = Phase::kLooking;
}

void OnlineRigNode::AfterLooking() {
  if (!have_axis_) {
    const auto axis = calibration::DominantWallAxis(lines_);
    if (!axis) {
      Fail("no wall in the laser scans of a full turn: the data cannot constrain the sonars (no wall seen)");
      return;
    }
    axis_rad_ = *axis;
    have_axis_ = true;
  }
  const geometry::Pose2 here = CurrentPose();
  const slam::GridLevel& level = front_end_.map().level(0);
  const calibration::RoomProbe probe = calibration::ProbeRoom(level, here.translation(), axis_rad_, options_.room);
  if (probe.closed()) {
    room_ = calibration::RoomInterior(probe, here.translation(), axis_rad_, options_.room.step_m);
    const Eigen::Vector2d size = room_.max - room_.min;
    std::fprintf(stderr, "\ncalibration-rig drive: room found: %.2f x %.2f m, walls at %.1f deg (room frame [%.2f, %.2f] x [%.2f, %.2f])\n",
                 size.x(), size.y(), axis_rad_ / kDeg, room_.min.x(), room_.max.x(), room_.min.y(), room_.max.y());
    const double need = 2 * options_.wall_margin_m + options_.min_room_side_m;
    if (size.x() < need || size.y() < need) {
      char b[200];
      std::snprintf(b, sizeof(b), "the room found is %.2f x %.2f m: too small for the manoeuvre (%.2f m from the walls needs %.2f m)",
                    size.x(), size.y(), options_.wall_margin_m, need);
      Fail(b);
      return;
    }
    manoeuvre_.emplace(calibration::RoomManoeuvre(room_.min, room_.max, options_.wall_margin_m), options_.manoeuvre);
    phase_ = Phase::kManoeuvre;
    return;
  }
  std::string open, seen;
  int side = -1;
  for (int k = 0; k < 4; ++k) {
    char b[64];
    std::snprintf(b, sizeof(b), " %s %s %.2f m", kSideNames[k], probe.sides[k].wall ? "wall at" : "open after",
                  probe.sides[k].distance_m);
    seen += b;
    if (probe.sides[k].wall) continue;
    open += std::string(open.empty() ? "" : ", ") + kSideNames[k];
    if (side < 0) side = k;
  }
  if (explorations_ >= options_.max_explorations) {
    Fail("no wall within the laser's range on side(s) " + open + " of the room after " + std::to_string(explorations_) +
         " moves: the room is not closed, the data cannot constrain the sonars (no wall seen)");
    return;
  }
  ++explorations_;
  const geometry::Pose2 r = InRoomFrame(here);
  const double a = side * M_PI / 2;
  const Eigen::Vector2d goal = r.translation() + options_.explore_step_m * Eigen::Vector2d(std::cos(a), std::sin(a));
  std::fprintf(stderr, "\ncalibration-rig drive: no wall seen on side(s) %s yet (%s): %.1f m towards %s, then looking again\n",
               open.c_str(), seen.c_str() + 1, options_.explore_step_m, kSideNames[side]);
  std::vector<ManoeuvreStep> steps = {ManoeuvreStep{ManoeuvreStep::Kind::kGoTo, 0.0, goal, 0.0}};
  const auto look = LookSteps();
  steps.insert(steps.end(), look.begin(), look.end());
  manoeuvre_.emplace(steps, options_.manoeuvre);
  phase_ = Phase::kExploring;
}

void OnlineRigNode::Tick(int64_t utime) {
  const double dt = last_tick_utime_ >= 0 ? (utime - last_tick_utime_) * 1e-6 : 0.0;
  if (first_tick_utime_ < 0) first_tick_utime_ = utime;
  last_tick_utime_ = utime;
  if (!finished() && sim_s() > options_.max_sim_s) {
    char b[160];
    std::snprintf(b, sizeof(b), "the drive did not finish in %.0f s (%s)", options_.max_sim_s, PhaseName(phase_));
    Fail(b);
  }
  if (phase_ == Phase::kWaiting && have_slam_) {
    if (options_.mode == OnlineRigOptions::Mode::kSurvey) {
      phase_ = Phase::kSurvey;
      goal_utime_ = utime;
      if (!NextSurveyGoal()) Fail("no goal of the covering route can be planned from the start on the floor plan");
    } else {
      StartLooking();
    }
  }
  command_ = {};
  if (phase_ == Phase::kSurvey) SurveyTick(utime, dt);
  if (phase_ == Phase::kLooking || phase_ == Phase::kExploring || phase_ == Phase::kManoeuvre) {
    command_ = manoeuvre_->Command(InRoomFrame(CurrentPose()), dt);
    if (manoeuvre_->done()) {
      command_ = {};
      if (phase_ == Phase::kManoeuvre) {
        phase_ = Phase::kDone;
      } else {
        AfterLooking();
      }
    }
  }
  Publish(utime);
}

bool OnlineRigNode::NextSurveyGoal() {
  for (;;) {
    const auto next = route_->Next(CurrentPose().translation());
    if (!next) return false;
    navigation::Goal goal;
    goal.id = "survey";
    goal.pose = {next->x(), next->y(), 0.0};
    goal.xy_tolerance_m = options_.goal_tolerance_m;
    if (navigator_->SetGoal(goal) == navigation::NavFailure::kNone) return true;
    ++goals_failed_;
  }
}

void OnlineRigNode::SurveyTick(int64_t utime, double dt) {
  if (!look_) look_.emplace(options_.look_around);
  if (kinematics::Twist turn; look_->Step(measured_twist_.omega_radps, dt, &turn)) {
    command_ = turn;
    goal_utime_ = utime;  // the first goal's time starts after the turn
    return;
  }
  localization::MclEstimate estimate;  // the SLAM pose stands in for the localizer
  estimate.pose = CurrentPose();
  estimate.state = localization::MclState::kLocalized;
  const navigation::NavOutput nav = navigator_->Step(utime, estimate, measured_twist_, dt > 0 ? dt : 0.05);
  const bool timed_out = (utime - goal_utime_) * 1e-6 > options_.goal_timeout_s;
  if (nav.state == navigation::NavState::kArrived || nav.state == navigation::NavState::kFailed || timed_out) {
    nav.state == navigation::NavState::kArrived ? ++goals_reached_ : ++goals_failed_;
    navigator_->CancelGoal();
    goal_utime_ = utime;
    command_ = {};
    if (!NextSurveyGoal()) phase_ = Phase::kDone;
    return;
  }
  command_ = nav.twist;
}

void OnlineRigNode::Publish(int64_t utime) {
  const drive_command_t msg = bridge::ToLcm(command_, utime, options_.robot_id);
  lcm_.publish(drive_channel_, &msg);
}

double OnlineRigNode::progress() const {
  switch (phase_) {
    case Phase::kWaiting: return 0.0;
    case Phase::kLooking:
    case Phase::kExploring: {
      const double each = kLookShare / (options_.max_explorations + 1);
      return std::min(kLookShare, each * (explorations_ + manoeuvre_->progress()));
    }
    case Phase::kManoeuvre: return kLookShare + (1.0 - kLookShare) * manoeuvre_->progress();
    case Phase::kSurvey:
      return route_->num_goals() > 0 ? std::max(0, route_->num_taken() - 1) / double(route_->num_goals()) : 0.0;
    case Phase::kDone: return 1.0;
    case Phase::kFailed: return 0.0;
  }
  return 0.0;
}

std::string OnlineRigNode::ProgressLine() const {
  const double p = progress();
  const int filled = static_cast<int>(std::lround(p * 20));
  const geometry::Pose2 pose = have_slam_ ? CurrentPose() : geometry::Pose2();
  char b[320];
  std::snprintf(b, sizeof(b), "[%s%s] %3.0f %% %s%s, t=%.0f s, %d scans (%d degenerate), SLAM pose (%.2f, %.2f, %.0f deg)",
                std::string(filled, '#').c_str(), std::string(20 - filled, '.').c_str(), 100.0 * p, PhaseName(phase_),
                phase_ == Phase::kManoeuvre
                    ? (" step " + std::to_string(manoeuvre_->step() + 1) + "/" + std::to_string(manoeuvre_->num_steps())).c_str()
                : phase_ == Phase::kSurvey
                    ? (" goal " + std::to_string(route_->num_taken()) + "/" + std::to_string(route_->num_goals()) + ", " +
                       std::to_string(goals_reached_) + " reached").c_str()
                    : "",
                sim_s(), front_end_.num_scans(), front_end_.num_degenerate(), pose.x, pose.y, pose.theta / kDeg);
  return b;
}

}  // namespace sonarfleet::rig
