#include "core/io/task_store.h"

#include <sqlite3.h>

#include <set>

#include "core/io/sqlite_db.h"
#include "core/io/sqlite_statement.h"

namespace sonarfleet::io {
namespace {

using fleet::TaskEvent;
using fleet::TaskRecord;
using fleet::TaskState;
using internal::Statement;

Result<TaskState> StateFromName(const std::string& name) {
  for (TaskState s : {TaskState::kQueued, TaskState::kAssigned, TaskState::kActive, TaskState::kPaused,
                      TaskState::kDone, TaskState::kFailed, TaskState::kCanceled})
    if (name == fleet::TaskStateName(s)) return s;
  return Result<TaskState>::Failure("unknown task state '" + name + "'");
}

constexpr const char* kTaskStoreSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS tasks (
  id TEXT PRIMARY KEY, priority INTEGER, x REAL, y REAL, theta REAL, tolerance_xy REAL,
  tolerance_theta REAL, pinned_robot TEXT, deadline_utime INTEGER, description TEXT,
  submit_utime INTEGER, state TEXT, robot_id TEXT, attempts INTEGER, updated_utime INTEGER, reason TEXT);
CREATE TABLE IF NOT EXISTS events (
  seq INTEGER PRIMARY KEY, utime INTEGER, task_id TEXT, state TEXT, robot_id TEXT, reason TEXT);
)sql";

}  // namespace

Result<std::unique_ptr<TaskStore>> TaskStore::Open(const std::string& path) {
  auto db = internal::OpenStore(path, {"task store", "meta", kTaskStoreSchema, kTaskStoreFormatVersion});
  if (!db) return Result<std::unique_ptr<TaskStore>>::Failure(db.error());
  return std::unique_ptr<TaskStore>(new TaskStore(*db, path));
}

TaskStore::~TaskStore() { sqlite3_close(db_); }

Status TaskStore::Exec(const std::string& sql) { return internal::ExecSql(db_, path_, sql); }

Status TaskStore::SaveChanges(const fleet::TaskBook& book) {
  const auto& history = book.history();
  if (saved_events_ >= history.size()) return OkStatus();
  if (auto s = Exec("BEGIN IMMEDIATE;"); !s) return s;
  auto fail = [&](const std::string& what) {
    const std::string e = path_ + ": " + what + ": " + sqlite3_errmsg(db_);
    Exec("ROLLBACK;");
    return Status::Failure(e);
  };
  std::set<std::string> touched;
  for (size_t i = saved_events_; i < history.size(); ++i) {
    const TaskEvent& e = history[i];
    Statement ins(db_, "INSERT INTO events (seq, utime, task_id, state, robot_id, reason) VALUES (?,?,?,?,?,?)");
    ins.Int(1, static_cast<int64_t>(i)).Int(2, e.utime).Text(3, e.task_id).Text(4, fleet::TaskStateName(e.state));
    ins.Text(5, e.robot_id).Text(6, e.reason);
    if (!ins.ok() || ins.Step() != SQLITE_DONE) return fail("writing event " + std::to_string(i));
    touched.insert(e.task_id);
  }
  for (const std::string& id : touched) {
    const TaskRecord* t = book.Find(id);
    if (!t) continue;
    Statement up(db_, "INSERT OR REPLACE INTO tasks VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    up.Text(1, t->spec.id).Int(2, t->spec.priority).Real(3, t->spec.target.x).Real(4, t->spec.target.y);
    up.Real(5, t->spec.target.theta).Real(6, t->spec.tolerance_xy_m).Real(7, t->spec.tolerance_theta_rad);
    up.Text(8, t->spec.robot_id).Int(9, t->spec.deadline_utime).Text(10, t->spec.description);
    up.Int(11, t->submit_utime).Text(12, fleet::TaskStateName(t->state)).Text(13, t->robot_id);
    up.Int(14, t->attempts).Int(15, t->updated_utime).Text(16, t->reason);
    if (!up.ok() || up.Step() != SQLITE_DONE) return fail("writing task " + id);
  }
  if (auto s = Exec("COMMIT;"); !s) {
    Exec("ROLLBACK;");
    return s;
  }
  saved_events_ = history.size();
  return OkStatus();
}

Status TaskStore::Load(fleet::TaskBook* book) {
  std::vector<TaskRecord> tasks;
  Statement q(db_, "SELECT * FROM tasks ORDER BY id");
  if (!q.ok()) return Status::Failure(path_ + ": " + sqlite3_errmsg(db_));
  while (q.Step() == SQLITE_ROW) {
    TaskRecord t;
    t.spec.id = q.ColText(0);
    t.spec.priority = static_cast<int>(q.ColInt(1));
    t.spec.target = {q.ColReal(2), q.ColReal(3), q.ColReal(4)};
    t.spec.tolerance_xy_m = q.ColReal(5);
    t.spec.tolerance_theta_rad = q.ColReal(6);
    t.spec.robot_id = q.ColText(7);
    t.spec.deadline_utime = q.ColInt(8);
    t.spec.description = q.ColText(9);
    t.submit_utime = q.ColInt(10);
    auto state = StateFromName(q.ColText(11));
    if (!state) return Status::Failure(path_ + ": task " + t.spec.id + ": " + state.error());
    t.state = *state;
    t.robot_id = q.ColText(12);
    t.attempts = static_cast<int>(q.ColInt(13));
    t.updated_utime = q.ColInt(14);
    t.reason = q.ColText(15);
    tasks.push_back(std::move(t));
  }
  std::vector<TaskEvent> history;
  Statement h(db_, "SELECT utime, task_id, state, robot_id, reason FROM events ORDER BY seq");
  if (!h.ok()) return Status::Failure(path_ + ": " + sqlite3_errmsg(db_));
  while (h.Step() == SQLITE_ROW) {
    auto state = StateFromName(h.ColText(2));
    if (!state) return Status::Failure(path_ + ": event of " + h.ColText(1) + ": " + state.error());
    history.push_back({h.ColInt(0), h.ColText(1), *state, h.ColText(3), h.ColText(4)});
  }
  saved_events_ = history.size();
  book->Restore(std::move(tasks), std::move(history));
  return OkStatus();
}

}  // namespace sonarfleet::io
