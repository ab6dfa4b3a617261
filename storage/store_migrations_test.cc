// The store's schema migrations on SQLite and PostgreSQL: idempotent, from the first
// version on, and a newer schema refused.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <vector>

#include "storage/migrations.h"
#include "storage/storage_test_support.h"
#include "storage/store.h"

namespace luxpose::storage {
namespace {

TEST_P(StoreTest, MigrationsAreIdempotentAcrossReopen) {
  AddCamera("cam-1");
  Reopen();
  Reopen();
  EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
  EXPECT_TRUE(store_->GetCamera("cam-1").ok());
}

// A database written by the first schema version opens with everything in it kept.
TEST_P(StoreTest, MigratesAFirstVersionDatabase) {
  if (postgres()) GTEST_SKIP() << "PostgreSQL starts at the current schema";
  store_.reset();
  std::filesystem::remove(where_);
  sqlite3* db = nullptr;
  sqlite3_open(where_.c_str(), &db);
  ASSERT_EQ(sqlite3_exec(db, Migrations(Dialect::kSqlite)[0], nullptr, nullptr, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(
                db,
                "INSERT INTO cameras (id, cell_id, description, boundaries_lux, "
                "min_samples_per_range, created_at) VALUES ('old', 'c', '', '165,200', "
                "8, 1); PRAGMA user_version = 1;",
                nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  Reopen();
  EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
  auto old = store_->GetCamera("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_FALSE(old->vision);
  EXPECT_TRUE(store_->InsertRun("old", {}, Acteck()).ok());
}

TEST_P(StoreTest, RefusesNewerSchema) {
  store_.reset();
  ASSERT_TRUE(Raw()
                  .Exec(postgres() ? "UPDATE luxpose_schema SET version = 99"
                                   : "PRAGMA user_version = 99")
                  .ok());
  auto s = Store::Open(where_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), Code::kFailedPrecondition);
}

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         EngineName);

}  // namespace
}  // namespace luxpose::storage
