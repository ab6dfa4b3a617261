// Store: the registry of luxpose, in SQLite (a file, the default) or PostgreSQL (a
// postgresql:// URL). Opens the database, brings its schema up to date, and hands out
// one table per concept: cameras, runs (with their samples), versions (with their
// aliases), extrinsics and verifications. Knows SQL and nothing of gRPC.
//
// Every query is scoped by camera. Thread-safe: the tables share one connection,
// serialized by one mutex; each write is one transaction. A written model version is
// never updated.
#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "storage/camera_table.h"
#include "storage/extrinsics_table.h"
#include "storage/run_table.h"
#include "storage/shared_database.h"
#include "storage/verification_table.h"
#include "storage/version_table.h"

namespace luxpose::storage {

class Store {
 public:
  // Opens the database at `path` (an SQLite file, created when missing, or a
  // postgresql:// URL), applies pending schema migrations and deletes the runs an
  // earlier server left incomplete.
  static Result<std::unique_ptr<Store>> Open(const std::string& path);
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // The schema version of this build (one numbering for both engines, migrations.h)
  // and the one the database is at.
  int SchemaVersion() const;
  Result<int> AppliedSchemaVersion();

  CameraTable& cameras() { return cameras_; }
  RunTable& runs() { return runs_; }
  VersionTable& versions() { return versions_; }
  ExtrinsicsTable& extrinsics() { return extrinsics_; }
  VerificationTable& verifications() { return verifications_; }

 private:
  explicit Store(Database db);
  Status Migrate();

  SharedDatabase shared_;
  CameraTable cameras_;
  RunTable runs_;
  VersionTable versions_;
  ExtrinsicsTable extrinsics_;
  VerificationTable verifications_;
};

}  // namespace luxpose::storage
