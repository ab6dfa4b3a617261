// The schema, as an ordered list of migrations per SQL engine. Migration i (0-based)
// brings a database from schema version i to i + 1 (SQLite: PRAGMA user_version;
// PostgreSQL: the luxpose_schema table). Append only: never edit a released one.
#pragma once

#include <vector>

#include "storage/backend.h"

namespace luxpose::storage {

const std::vector<const char*>& Migrations(Dialect dialect);

}  // namespace luxpose::storage
