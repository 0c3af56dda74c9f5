#include "core/fleet/task_book.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::fleet {
namespace {

TaskSpec Spec(const std::string& id, int priority = 0) {
  TaskSpec s;
  s.id = id;
  s.priority = priority;
  s.target = {1.0, 2.0, 0.0};
  return s;
}

TEST(TaskBook, QueueOrderIsPriorityThenSubmissionTime) {
  TaskBook book;
  ASSERT_TRUE(book.Submit(Spec("late-high", 5), 30));
  ASSERT_TRUE(book.Submit(Spec("early-low", 0), 10));
  ASSERT_TRUE(book.Submit(Spec("early-high", 5), 20));
  const auto q = book.Queue();
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0]->spec.id, "early-high");
  EXPECT_EQ(q[1]->spec.id, "late-high");
  EXPECT_EQ(q[2]->spec.id, "early-low");
}

TEST(TaskBook, ResubmitIsIdempotentAndConflictsAreErrors) {
  TaskBook book;
  auto first = book.Submit(Spec("t1"), 1);
  ASSERT_TRUE(first);
  EXPECT_TRUE(*first);
  auto again = book.Submit(Spec("t1"), 2);
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again);
  EXPECT_FALSE(book.Submit(Spec("t1", 9), 3));
  EXPECT_FALSE(book.Submit(Spec(""), 3));
  TaskSpec nan = Spec("t2");
  nan.target.x = std::nan("");
  EXPECT_FALSE(book.Submit(nan, 3));
  EXPECT_EQ(book.tasks().size(), 1u);
}

TEST(TaskBook, LifecycleWithRedispatchAndHistory) {
  TaskBook book({/*max_attempts=*/2});
  ASSERT_TRUE(book.Submit(Spec("t1"), 1));
  ASSERT_TRUE(book.Assign("t1", "r0", 2));
  EXPECT_FALSE(book.Assign("t1", "r1", 2)) << "not queued any more";
  EXPECT_EQ(book.TaskOf("r0")->spec.id, "t1");
  ASSERT_TRUE(book.MarkActive("t1", 3));
  ASSERT_TRUE(book.Requeue("t1", "r0 lost", 4));  // first robot failed
  EXPECT_EQ(book.TaskOf("r0"), nullptr);
  EXPECT_EQ(book.Find("t1")->state, TaskState::kQueued);
  ASSERT_TRUE(book.Assign("t1", "r1", 5));
  ASSERT_TRUE(book.Requeue("t1", "r1 stuck", 6));  // second attempt fails too: the task fails
  EXPECT_EQ(book.Find("t1")->state, TaskState::kFailed);
  EXPECT_FALSE(book.Cancel("t1", 7, "late")) << "finished tasks stay finished";
  ASSERT_EQ(book.history().size(), 6u);
  EXPECT_EQ(book.history()[3].state, TaskState::kQueued);
  EXPECT_EQ(book.history()[3].reason, "r0 lost");
}

TEST(TaskBook, PinnedRobotsPauseResumeAndDeadlines) {
  TaskBook book;
  TaskSpec pinned = Spec("p");
  pinned.robot_id = "r2";
  ASSERT_TRUE(book.Submit(pinned, 1));
  EXPECT_FALSE(book.Assign("p", "r0", 2));
  ASSERT_TRUE(book.Assign("p", "r2", 2));
  ASSERT_TRUE(book.Pause("p", 3));
  ASSERT_TRUE(book.Resume("p", 4));
  EXPECT_EQ(book.Find("p")->state, TaskState::kAssigned) << "a paused task keeps its robot";
  ASSERT_TRUE(book.Finish("p", true, "", 5));
  EXPECT_EQ(book.Find("p")->state, TaskState::kDone);

  TaskSpec soon = Spec("d");
  soon.deadline_utime = 100;
  ASSERT_TRUE(book.Submit(soon, 10));
  EXPECT_TRUE(book.ExpireDeadlines(100).empty());
  EXPECT_EQ(book.ExpireDeadlines(101), std::vector<std::string>{"d"});
  EXPECT_EQ(book.Find("d")->state, TaskState::kFailed);
  EXPECT_FALSE(book.Finish("missing", true, "", 1));
}

}  // namespace
}  // namespace sonarfleet::fleet
