#pragma once
// Opening the fleet server's SQLite stores the same way: WAL journal, synchronous=FULL (a
// committed transaction survives a kill -9 or a power cut), the store's schema, and a
// format version in the store's meta table checked against this build.
#include <string>

#include "core/common/result.h"

struct sqlite3;

namespace sonarfleet::io::internal {

struct StoreSchema {
  const char* kind;        // "task store", in messages
  const char* meta_table;  // (key TEXT PRIMARY KEY, value TEXT) created by `schema`
  const char* schema;      // CREATE TABLE IF NOT EXISTS ...
  int format_version;
};

// The open database, or a failure naming `path` (not SQLite, other format version, ...).
Result<sqlite3*> OpenStore(const std::string& path, const StoreSchema& schema);

// Runs `sql`; a failure names `path` and SQLite's message.
Status ExecSql(sqlite3* db, const std::string& path, const std::string& sql);

}  // namespace sonarfleet::io::internal
