#include "core/io/sqlite_db.h"

#include <sqlite3.h>

#include "core/io/sqlite_statement.h"

namespace sonarfleet::io::internal {

Status ExecSql(sqlite3* db, const std::string& path, const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err ? err : sqlite3_errmsg(db);
    sqlite3_free(err);
    return Status::Failure(path + ": " + e);
  }
  return OkStatus();
}

Result<sqlite3*> OpenStore(const std::string& path, const StoreSchema& schema) {
  using R = Result<sqlite3*>;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string e = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return R::Failure(path + ": cannot open database (" + e + ")");
  }
  auto fail = [&](const std::string& e) {
    sqlite3_close(db);
    return R::Failure(e);
  };
  sqlite3_busy_timeout(db, 5000);  // another store of the process may share the file
  for (const char* sql : {"PRAGMA journal_mode=WAL;", "PRAGMA synchronous=FULL;", schema.schema}) {
    if (auto s = ExecSql(db, path, sql); !s) return fail(s.error());
  }
  const std::string version = std::to_string(schema.format_version);
  {
    Statement get(db, (std::string("SELECT value FROM ") + schema.meta_table + " WHERE key = 'format_version'").c_str());
    if (!get.ok()) return fail(path + ": " + sqlite3_errmsg(db));
    if (get.Step() == SQLITE_ROW) {
      if (get.ColText(0) != version)
        return fail(path + ": " + schema.kind + " format version " + get.ColText(0) + ", this build reads " + version);
      return db;
    }
  }
  if (auto s = ExecSql(db, path,
                       std::string("INSERT INTO ") + schema.meta_table + " VALUES ('format_version', '" + version + "');");
      !s)
    return fail(s.error());
  return db;
}

}  // namespace sonarfleet::io::internal
