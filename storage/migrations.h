// The schema, as an ordered list of migrations. Migration i (0-based) brings the
// database from PRAGMA user_version i to i + 1. Append only: never edit a released one.
#pragma once

#include <vector>

namespace luxpose::storage {

const std::vector<const char*>& Migrations();

}  // namespace luxpose::storage
