#include "storage/store.h"

#include "storage/migrations.h"

namespace luxpose::storage {

Store::Store(Database db)
    : shared_(std::move(db)),
      cameras_(shared_),
      runs_(shared_),
      versions_(shared_),
      extrinsics_(shared_),
      verifications_(shared_) {}

Result<std::unique_ptr<Store>> Store::Open(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto db, Database::Open(path));
  std::unique_ptr<Store> store(new Store(std::move(db)));
  LUXPOSE_RETURN_IF_ERROR(store->Migrate());
  LUXPOSE_RETURN_IF_ERROR(store->runs_.DeleteIncomplete());
  return store;
}

int Store::SchemaVersion() const { return LatestSchemaVersion(); }

Result<int> Store::AppliedSchemaVersion() {
  std::lock_guard lock(shared_.mu);
  return storage::AppliedSchemaVersion(shared_.db);
}

Status Store::Migrate() {
  std::lock_guard lock(shared_.mu);
  return storage::Migrate(shared_.db);
}

}  // namespace luxpose::storage
