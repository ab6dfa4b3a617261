// The store fixture of the storage suites (storage/*_test.cc): one store per test, on a
// temporary SQLite file or in a PostgreSQL schema of its own.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "storage/database.h"
#include "storage/store.h"
#include "testing/bundled_run.h"
#include "testing/temp_dir.h"

namespace luxpose::storage {

// The whole suite runs on both engines: SQLite on a temporary file, and PostgreSQL on
// the server named by LUXPOSE_TEST_PG_URL (scripts/test starts a throwaway cluster), in
// a schema of its own per test so that tests may run in parallel.
class StoreTest : public ::testing::TestWithParam<Dialect> {
 protected:
  bool postgres() const { return GetParam() == Dialect::kPostgres; }

  void SetUp() override {
    if (postgres()) {
      const char* url = std::getenv("LUXPOSE_TEST_PG_URL");
      if (url == nullptr || *url == 0) {
        if (std::getenv("LUXPOSE_REQUIRE_PG"))
          FAIL() << "LUXPOSE_REQUIRE_PG is set but LUXPOSE_TEST_PG_URL is not";
        GTEST_SKIP() << "no PostgreSQL: set LUXPOSE_TEST_PG_URL (scripts/test does)";
      }
      schema_ = "t" + std::to_string(::getpid());
      admin_url_ = url;
      auto admin = Database::Open(admin_url_);
      ASSERT_TRUE(admin.ok()) << admin.status().ToString();
      ASSERT_TRUE(admin
                      ->Exec("DROP SCHEMA IF EXISTS " + schema_ +
                             " CASCADE; CREATE SCHEMA " + schema_)
                      .ok());
      where_ = admin_url_ + (admin_url_.find('?') == std::string::npos ? "?" : "&") +
               "options=-csearch_path%3D" + schema_;
    } else {
      where_ = dir_.File("luxpose.db");
    }
    Reopen();
  }
  void TearDown() override {
    store_.reset();
    if (!schema_.empty()) {
      auto admin = Database::Open(admin_url_);
      if (admin.ok()) (void)admin->Exec("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE");
    }
  }
  void Reopen() {
    store_.reset();
    auto s = Store::Open(where_);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
  }
  Camera AddCamera(const std::string& id) {
    Camera c;
    c.id = id;
    c.cell_id = "cell-1";
    c.boundaries_lux = {165, 200};
    auto r = store_->cameras().Create(c);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return *r;
  }
  static std::vector<Sample> Acteck() { return luxpose::testing::BundledRun(); }
  // A second connection, beside the store's.
  Database Raw() {
    auto db = Database::Open(where_);
    EXPECT_TRUE(db.ok()) << db.status().ToString();
    return std::move(db).value();
  }
  int64_t CountRows(const std::string& table) {
    Database db = Raw();
    auto st = db.Prepare("SELECT COUNT(*) FROM " + table);
    EXPECT_TRUE(st.ok() && st->Step());
    return st->Int(0);
  }

  std::string where_;
  std::string admin_url_, schema_;
  luxpose::testing::TempDir dir_;  // the SQLite file's
  std::unique_ptr<Store> store_;
};

// The instantiation's suffix: Engines/StoreTest.Name/Sqlite or .../Postgres.
inline std::string EngineName(const ::testing::TestParamInfo<Dialect>& info) {
  return info.param == Dialect::kSqlite ? "Sqlite" : "Postgres";
}

}  // namespace luxpose::storage
