#include "core/io/task_store.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

fleet::TaskSpec Spec(const std::string& id, double x) {
  fleet::TaskSpec s;
  s.id = id;
  s.target = {x, 1.0, 0.5};
  s.priority = 2;
  s.description = "to the 'board'";  // quotes must survive
  return s;
}

TEST(TaskStore, ARestartedServerResumesWhereItWas) {
  testing_support::ScratchDir dir("store");
  const std::string path = dir.Path("fleet.db");
  {
    auto store = TaskStore::Open(path);
    ASSERT_TRUE(store) << store.error();
    fleet::TaskBook book;
    ASSERT_TRUE(book.Submit(Spec("t1", 1.0), 10));
    ASSERT_TRUE(book.Submit(Spec("t2", 2.0), 11));
    ASSERT_TRUE((*store)->SaveChanges(book));
    ASSERT_TRUE(book.Assign("t1", "r0", 12));
    ASSERT_TRUE(book.MarkActive("t1", 13));
    ASSERT_TRUE((*store)->SaveChanges(book));
  }
  auto store = TaskStore::Open(path);
  ASSERT_TRUE(store) << store.error();
  fleet::TaskBook book;
  ASSERT_TRUE((*store)->Load(&book));
  ASSERT_EQ(book.tasks().size(), 2u);
  EXPECT_EQ(book.Find("t1")->state, fleet::TaskState::kActive);
  EXPECT_EQ(book.Find("t1")->robot_id, "r0");
  EXPECT_EQ(book.Find("t2")->spec, Spec("t2", 2.0));
  EXPECT_EQ(book.history().size(), 4u);
  // It goes on from there, and only new events are written.
  ASSERT_TRUE(book.Finish("t1", true, "", 14));
  ASSERT_TRUE((*store)->SaveChanges(book));
  fleet::TaskBook again;
  ASSERT_TRUE((*store)->Load(&again));
  EXPECT_EQ(again.history().size(), 5u);
  EXPECT_EQ(again.Find("t1")->state, fleet::TaskState::kDone);
}

// kill -9 right after SaveChanges returns: nothing acknowledged is lost.
TEST(TaskStore, AKilledWriterLosesNothingItSaved) {
  testing_support::ScratchDir dir("store");
  const std::string path = dir.Path("fleet.db");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto store = TaskStore::Open(path);
    if (!store) _exit(3);
    fleet::TaskBook book;
    for (int i = 0; i < 50; ++i) {
      book.Submit(Spec("t" + std::to_string(i), i), i);
      if (!(*store)->SaveChanges(book)) _exit(4);
    }
    kill(getpid(), SIGKILL);  // no destructor, no close
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  auto store = TaskStore::Open(path);
  ASSERT_TRUE(store) << store.error();
  fleet::TaskBook book;
  ASSERT_TRUE((*store)->Load(&book));
  EXPECT_EQ(book.tasks().size(), 50u);
}

TEST(TaskStore, RefusesFilesThatAreNotTaskStores) {
  testing_support::ScratchDir dir("store");
  const std::string junk = dir.Write("junk.db", std::string(4096, 'x'));
  auto r = TaskStore::Open(junk);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("junk.db"), std::string::npos) << r.error();
  EXPECT_FALSE(TaskStore::Open(dir.Path("no/such/dir/fleet.db")));
}

}  // namespace
}  // namespace sonarfleet::io
