// SQLite behind Database: one connection to a file, WAL journaling, synchronous=FULL.
#include <sqlite3.h>

#include "storage/backend.h"

namespace luxpose::storage::backend {
namespace {

class SqliteStatement final : public StatementImpl {
 public:
  SqliteStatement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  ~SqliteStatement() override { sqlite3_finalize(stmt_); }

  Status BindInt(int index, int64_t value) override {
    return Check(sqlite3_bind_int64(stmt_, index, value), index);
  }
  Status BindDouble(int index, double value) override {
    return Check(sqlite3_bind_double(stmt_, index, value), index);
  }
  Status BindText(int index, const std::string& value) override {
    return Check(sqlite3_bind_text(stmt_, index, value.data(),
                                   static_cast<int>(value.size()), SQLITE_TRANSIENT),
                 index);
  }
  Status BindNull(int index) override {
    return Check(sqlite3_bind_null(stmt_, index), index);
  }
  Result<bool> Step() override {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return Internal(std::string("sqlite: ") + sqlite3_errmsg(db_));
  }
  void Reset() override {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  int64_t Int(int column) const override { return sqlite3_column_int64(stmt_, column); }
  double Double(int column) const override {
    return sqlite3_column_double(stmt_, column);
  }
  bool IsNull(int column) const override {
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
  }
  std::string Text(int column) const override {
    const unsigned char* text = sqlite3_column_text(stmt_, column);
    if (text == nullptr) return "";
    return std::string(reinterpret_cast<const char*>(text),
                       sqlite3_column_bytes(stmt_, column));
  }

 private:
  Status Check(int rc, int index) {
    if (rc == SQLITE_OK) return Status::Ok();
    return Internal("sqlite bind of parameter " + std::to_string(index) + ": " +
                    sqlite3_errstr(rc));
  }

  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

class SqliteConnection final : public ConnectionImpl {
 public:
  explicit SqliteConnection(sqlite3* db) : db_(db) {}
  ~SqliteConnection() override { sqlite3_close_v2(db_); }

  Dialect dialect() const override { return Dialect::kSqlite; }

  Status CopyIn(const std::string&, const std::string&) override {
    return Status(Code::kUnimplemented, "COPY is PostgreSQL's; SQLite inserts rows");
  }

  Status Exec(const std::string& sql) override {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) == SQLITE_OK)
      return Status::Ok();
    std::string message = err ? err : "unknown error";
    sqlite3_free(err);
    return Internal("sqlite: " + message);
  }

  Result<std::unique_ptr<StatementImpl>> Prepare(const std::string& sql) override {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      return Internal(std::string("sqlite prepare: ") + sqlite3_errmsg(db_));
    }
    return std::unique_ptr<StatementImpl>(new SqliteStatement(db_, stmt));
  }

  int64_t Changes() const override { return sqlite3_changes64(db_); }

  // BEGIN IMMEDIATE takes the write lock at once: writers queue here rather than fail
  // half way. A deferred-durability transaction commits with synchronous=NORMAL (in WAL
  // mode: safe against a crash of the process, synced by the next FULL commit).
  Status Begin(bool durable) override {
    if (!durable) LUXPOSE_RETURN_IF_ERROR(Exec("PRAGMA synchronous=NORMAL"));
    deferred_ = !durable;
    Status s = Exec("BEGIN IMMEDIATE");
    if (!s.ok()) RestoreSync();
    return s;
  }
  Status Commit() override {
    Status s = Exec("COMMIT");
    if (s.ok()) RestoreSync();
    return s;
  }
  Status Rollback() override {
    Status s = Exec("ROLLBACK");
    RestoreSync();
    return s;
  }

  Result<int> SchemaVersion() override {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, "PRAGMA user_version", -1, &stmt, nullptr) != SQLITE_OK)
      return Internal(std::string("sqlite user_version: ") + sqlite3_errmsg(db_));
    int version = -1;
    if (sqlite3_step(stmt) == SQLITE_ROW) version = sqlite3_column_int(stmt, 0);
    sqlite3_finalize(stmt);
    if (version < 0) return Internal("sqlite: cannot read user_version");
    return version;
  }
  Status SetSchemaVersion(int version) override {
    return Exec("PRAGMA user_version = " + std::to_string(version));
  }
  std::string LastError() const override { return sqlite3_errmsg(db_); }

 private:
  void RestoreSync() {
    if (deferred_) (void)Exec("PRAGMA synchronous=FULL");
    deferred_ = false;
  }

  sqlite3* db_;
  bool deferred_ = false;
};

}  // namespace

Result<std::unique_ptr<ConnectionImpl>> OpenSqlite(const std::string& path) {
  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(
      path.c_str(), &raw,
      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  auto conn = std::make_unique<SqliteConnection>(raw);
  if (rc != SQLITE_OK) {
    return Status(Code::kUnavailable, "cannot open database '" + path + "': " +
                                          (raw ? sqlite3_errmsg(raw) : "out of memory"));
  }
  sqlite3_busy_timeout(raw, 5000);
  // Pages of 16 KiB (new files only): fewer, larger pages make bulk sample inserts
  // about a third faster.
  LUXPOSE_RETURN_IF_ERROR(conn->Exec("PRAGMA page_size=16384"));
  LUXPOSE_RETURN_IF_ERROR(conn->Exec("PRAGMA journal_mode=WAL"));
  LUXPOSE_RETURN_IF_ERROR(conn->Exec("PRAGMA synchronous=FULL"));
  LUXPOSE_RETURN_IF_ERROR(conn->Exec("PRAGMA foreign_keys=ON"));
  return std::unique_ptr<ConnectionImpl>(std::move(conn));
}

}  // namespace luxpose::storage::backend
