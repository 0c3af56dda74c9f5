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

// A task that made no progress with robot a (a spot its sonars cannot localize in, a
// blocked door) is tried by another free robot next, even a farther one; with no other
// free robot it goes back to a.
TEST(Dispatcher, ARequeuedTaskGoesToAnotherRobotFirst) {
  TaskBook book;
  ASSERT_TRUE(book.Submit(At("t", 1.0), 1));
  ASSERT_TRUE(book.Assign("t", "a", 2));
  ASSERT_TRUE(book.Requeue("t", "robot a made no progress", 3));
  EXPECT_EQ(book.Find("t")->requeued_from, "a");
  const std::vector<RobotView> both = {{"a", {0, 0, 0}}, {"b", {8, 0, 0}}};
  EXPECT_EQ(RobotOfTask(PlanDispatch(both, book.Queue(), Distance)).at("t"), "b");
  const std::vector<RobotView> only_a = {{"a", {0, 0, 0}}};
  EXPECT_EQ(RobotOfTask(PlanDispatch(only_a, book.Queue(), Distance)).at("t"), "a");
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
