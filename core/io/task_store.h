#pragma once
// The fleet server's durable task record in SQLite (an embedded real database): every
// task with its current state and the full event history. Each SaveChanges() is one
// transaction with synchronous=FULL in WAL mode, so once it returns the change survives
// a kill -9 or a power cut, and a half-written change is never seen.
#include <memory>
#include <string>

#include "core/common/result.h"
#include "core/fleet/task_book.h"

struct sqlite3;

namespace sonarfleet::io {

inline constexpr int kTaskStoreFormatVersion = 1;

class TaskStore {
 public:
  // Opens or creates the database; fails on a file that is not ours or of another format
  // version, naming the file.
  static Result<std::unique_ptr<TaskStore>> Open(const std::string& path);
  ~TaskStore();
  TaskStore(const TaskStore&) = delete;
  TaskStore& operator=(const TaskStore&) = delete;

  // Writes the events of `book` not written yet and the current record of every task
  // they touch. Call after each change the server acknowledges.
  Status SaveChanges(const fleet::TaskBook& book);
  // Fills `book` with everything stored (for a restarted server).
  Status Load(fleet::TaskBook* book);
  const std::string& path() const { return path_; }

 private:
  TaskStore(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  Status Exec(const std::string& sql);
  sqlite3* db_;
  std::string path_;
  size_t saved_events_ = 0;
};

}  // namespace sonarfleet::io
