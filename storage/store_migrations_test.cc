// The store's schema migrations on SQLite and PostgreSQL: idempotent, from the first
// version on, from every version of the numbering before PostgreSQL shared SQLite's,
// the same schema on both engines, and a newer schema refused.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "storage/legacy_schema_test_data.h"
#include "storage/migrations.h"
#include "storage/storage_test_support.h"
#include "storage/store.h"

namespace luxpose::storage {
namespace {

// Every table's columns as "table.column", tables by name and columns in their order,
// without the engines' own tables (sqlite_sequence, luxpose_schema).
std::vector<std::string> SchemaColumns(Database& db) {
  auto s = db.Prepare(
      db.dialect() == Dialect::kSqlite
          ? "SELECT m.name, p.name FROM sqlite_master m, pragma_table_info(m.name) p "
            "WHERE m.type = 'table' AND m.name NOT LIKE 'sqlite_%' ORDER BY p.cid"
          : "SELECT table_name, column_name FROM information_schema.columns WHERE "
            "table_schema = current_schema() AND table_name <> 'luxpose_schema' "
            "ORDER BY ordinal_position");
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  std::vector<std::pair<std::string, std::string>> columns;
  while (s->Step()) columns.emplace_back(s->Text(0), s->Text(1));
  EXPECT_TRUE(s->status().ok()) << s->status().ToString();
  // Sorted here, not in SQL: PostgreSQL's collation would order names unlike SQLite.
  std::stable_sort(columns.begin(), columns.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [table, column] : columns) out.push_back(table + "." + column);
  return out;
}

class MigrationTest : public StoreTest {
 protected:
  // Leaves an empty database where the store was (and no store).
  void Wipe() {
    store_.reset();
    if (postgres()) {
      auto admin = Database::Open(admin_url_);
      ASSERT_TRUE(admin.ok()) << admin.status().ToString();
      ASSERT_TRUE(admin
                      ->Exec("DROP SCHEMA IF EXISTS " + schema_ +
                             " CASCADE; CREATE SCHEMA " + schema_)
                      .ok());
      return;
    }
    for (const char* suffix : {"", "-wal", "-shm"})
      std::filesystem::remove(where_ + suffix);
  }
  // A database as a server before the one numbering left it at `version` of its own
  // engine's numbering, with one camera in it.
  void BuildLegacy(int version) {
    Wipe();
    const auto& steps = postgres() ? legacy::LegacyPostgresMigrations()
                                   : legacy::LegacySqliteMigrations();
    Database db = Raw();
    for (int i = 0; i < version; ++i) ASSERT_TRUE(db.Exec(steps[i]).ok()) << i;
    ASSERT_TRUE(db.SetSchemaVersion(version).ok());
    ASSERT_TRUE(db.Exec("INSERT INTO cameras (id, cell_id, description, boundaries_lux, "
                        "min_samples_per_range, created_at) VALUES ('old', 'c', '', "
                        "'165,200', 8, 1)")
                    .ok());
  }
  static int LegacyLatest(bool postgres) {
    return static_cast<int>(postgres ? legacy::LegacyPostgresMigrations().size()
                                     : legacy::LegacySqliteMigrations().size());
  }
};

TEST_P(StoreTest, MigrationsAreIdempotentAcrossReopen) {
  AddCamera("cam-1");
  Reopen();
  Reopen();
  EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
  EXPECT_TRUE(store_->cameras().Get("cam-1").ok());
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
  auto old = store_->cameras().Get("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_FALSE(old->vision);
  EXPECT_TRUE(store_->runs().Insert("old", {}, Acteck()).ok());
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

// Both engines reach the same tables with the same columns, in the same order.
TEST_P(MigrationTest, BothEnginesReachTheSameSchema) {
  if (!postgres()) GTEST_SKIP() << "compared with SQLite in the Postgres variant";
  const auto sqlite_file = dir_.path() / "sqlite.db";
  {
    auto sqlite = Store::Open(sqlite_file.string());
    ASSERT_TRUE(sqlite.ok()) << sqlite.status().ToString();
  }
  auto sqlite_db = Database::Open(sqlite_file.string());
  ASSERT_TRUE(sqlite_db.ok());
  Database pg = Raw();
  const auto sqlite_columns = SchemaColumns(*sqlite_db);
  EXPECT_FALSE(sqlite_columns.empty());
  EXPECT_EQ(SchemaColumns(pg), sqlite_columns);
}

// A database at any version of the numbering before PostgreSQL shared SQLite's (SQLite
// 1..10, PostgreSQL 1..8) opens, keeps its rows, records the one numbering's latest
// and reaches the schema of a new database.
TEST_P(MigrationTest, OpensEveryVersionOfTheOldNumbering) {
  const auto fresh = [&] {
    Database db = Raw();
    return SchemaColumns(db);
  }();
  for (int version = 1; version <= LegacyLatest(postgres()); ++version) {
    SCOPED_TRACE("old schema version " + std::to_string(version));
    BuildLegacy(version);
    Reopen();
    ASSERT_TRUE(store_);
    EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
    EXPECT_EQ(*Raw().SchemaVersion(), LatestSchemaVersion());
    Database db = Raw();
    EXPECT_EQ(SchemaColumns(db), fresh);
    EXPECT_TRUE(store_->cameras().Get("old").ok());
  }
}

// A database of today's latest schema before the one numbering keeps working whole:
// runs with their samples stored, read, and deleted with their camera.
TEST_P(MigrationTest, OldLatestDatabaseWorks) {
  BuildLegacy(LegacyLatest(postgres()));
  Reopen();
  ASSERT_TRUE(store_);
  auto run = store_->runs().Insert("old", {}, Acteck());
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  auto set = store_->runs().LoadTrainingSet("old", {});
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  EXPECT_EQ(set->samples.size(), Acteck().size());
  ASSERT_TRUE(store_->cameras().Delete("old").ok());
  EXPECT_EQ(CountRows("samples"), 0);
}

INSTANTIATE_TEST_SUITE_P(Engines, MigrationTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         EngineName);

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         EngineName);

}  // namespace
}  // namespace luxpose::storage
