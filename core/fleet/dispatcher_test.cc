#include "core/fleet/dispatcher.h"

#include <gtest/gtest.h>

#include <map>

#include "core/fleet/assignment.h"

namespace sonarfleet::fleet {
namespace {

double Distance(const RobotView& r, const TaskSpec& t) {
  return (r.pose.translation() - t.target.translation()).norm();
}

std::map<std::string, std::string> RobotOfTask(const std::vector<Dispatch>& d) {
  std::map<std::string, std::string> m;
  for (const auto& x : d) m[x.task_id] = x.robot_id;
  return m;
}

TaskSpec At(const std::string& id, double x, int priority = 0) {
  TaskSpec s;
  s.id = id;
  s.target = {x, 0, 0};
  s.priority = priority;
  return s;
}

TEST(Dispatcher, HigherPriorityFirstThenNearestOverall) {
  TaskBook book;
  ASSERT_TRUE(book.Submit(At("low-near-a", 0.5), 1));
  ASSERT_TRUE(book.Submit(At("urgent-far", 9.0, 5), 2));
  ASSERT_TRUE(book.Submit(At("low-near-b", 1.5), 3));
  const std::vector<RobotView> robots = {{"a", {0, 0, 0}}, {"b", {2, 0, 0}}};
  const auto m = RobotOfTask(PlanDispatch(robots, book.Queue(), Distance));
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.at("urgent-far"), "b") << "the urgent task takes the robot nearest to it";
  EXPECT_EQ(m.at("low-near-a"), "a") << "the earlier of the equal-priority tasks is served first";
  EXPECT_EQ(m.count("low-near-b"), 0u);
}

TEST(Dispatcher, PinnedAndUnreachableTasks) {
  TaskBook book;
  TaskSpec pinned = At("pinned", 0.0);
  pinned.robot_id = "far";
  ASSERT_TRUE(book.Submit(pinned, 1));
  ASSERT_TRUE(book.Submit(At("island", 50.0), 2));
  const std::vector<RobotView> robots = {{"near", {0, 0, 0}}, {"far", {10, 0, 0}}};
  auto cost = [](const RobotView& r, const TaskSpec& t) {
    return t.target.x > 40 ? kInfeasible : Distance(r, t);
  };
  const auto m = RobotOfTask(PlanDispatch(robots, book.Queue(), cost));
  EXPECT_EQ(m.at("pinned"), "far");
  EXPECT_EQ(m.count("island"), 0u) << "no robot can reach it: it waits";
  EXPECT_TRUE(PlanDispatch({}, book.Queue(), cost).empty());
}

}  // namespace
}  // namespace sonarfleet::fleet
