// The schema, as one ordered list of migrations for both SQL engines, with one
// numbering: migration i (0-based) brings a database from schema version i to i + 1
// (recorded in SQLite's PRAGMA user_version, PostgreSQL's luxpose_schema table). A
// migration has PostgreSQL SQL of its own only where the engines differ. Append only:
// never edit a released one.
//
// Until version 11 PostgreSQL counted on its own: its 1 was SQLite's 1..4 at once, and
// its 2..8 are 5..11 here. A PostgreSQL database recording 1..8 is read as 4..11 and
// recorded in this numbering when next migrated; this numbering never records less
// than 11 on PostgreSQL, since a database migrates to the latest in one transaction.
// SQLite's numbering is unchanged (its 11 is PostgreSQL's alone, nothing for SQLite).
#pragma once

#include <vector>

#include "common/status.h"
#include "storage/backend.h"
#include "storage/database.h"

namespace luxpose::storage {

// Each migration's SQL for `dialect`, in order ("" where it has nothing to do).
std::vector<const char*> Migrations(Dialect dialect);
// The schema version of this build, the same for both engines.
int LatestSchemaVersion();

// The version the database is at, in this numbering. Called with the database's user
// serialized (the Store's mutex held).
Result<int> AppliedSchemaVersion(Database& db);
// Applies the pending migrations in one transaction; FAILED_PRECONDITION for a
// database newer than this build. An up-to-date database is not written.
Status Migrate(Database& db);

}  // namespace luxpose::storage
