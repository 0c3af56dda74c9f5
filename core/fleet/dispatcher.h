#pragma once
// Which free robot gets which queued task. Priority first: the highest priority level is
// assigned optimally (SolveAssignment over the free robots' estimated costs), then the
// next level gets the robots left over, and so on. A task pinned to a robot is only
// feasible for that robot; a task no free robot can reach waits in the queue. A task
// re-queued from a robot (it failed, made no progress, went lost) goes to another free
// robot if there is one (kRetryElsewhereCost on top of the first one's cost), else
// back to the same one.
#include <functional>
#include <string>
#include <vector>

#include "core/fleet/task_book.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::fleet {

struct RobotView {
  std::string id;
  geometry::Pose2 pose;  // map frame, estimated
};

struct Dispatch {
  std::string task_id;
  std::string robot_id;
  double cost = 0.0;
};

inline constexpr double kRetryElsewhereCost = 1e6;

// Estimated cost for a robot to do a task (seconds or metres), or kInfeasible.
using CostFunction = std::function<double(const RobotView& robot, const TaskSpec& task)>;

// `free_robots`: robots able to take a task now (healthy, localized, idle).
// `queue`: TaskBook::Queue() order (priority desc).
std::vector<Dispatch> PlanDispatch(const std::vector<RobotView>& free_robots,
                                   const std::vector<const TaskRecord*>& queue, const CostFunction& cost);

}  // namespace sonarfleet::fleet
