// Database: one connection to the registry's SQL engine, SQLite (a file, the default) or
// PostgreSQL (a postgresql:// URL), with errors as Status values. Statements are
// written in SQLite's dialect with ? placeholders; what differs between the engines
// (placeholders, schema version, durability of a commit) is handled here.
//
// Not thread-safe: the owner (Store) serializes all use of one Database.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/status.h"
#include "storage/backend.h"

namespace luxpose::storage {

class Statement {
 public:
  explicit Statement(std::unique_ptr<backend::StatementImpl> impl)
      : impl_(std::move(impl)) {}

  // Parameters are 1-based, as in SQLite. A failed bind (say, an index past the
  // statement's parameters) makes the next Step or Run fail.
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, const std::string& value);
  Statement& BindNull(int index);
  Statement& Bind(int index, std::optional<int64_t> value);
  Statement& Bind(int index, std::optional<double> value);

  // Advances to the next row: true with a row, false when done; a failure is kept in
  // status() and ends iteration.
  bool Step();
  // Runs a statement that returns no rows.
  Status Run();
  // Clears bindings and rewinds for reuse.
  void Reset();
  const Status& status() const { return status_; }

  int64_t Int(int column) const { return impl_->Int(column); }
  double Double(int column) const { return impl_->Double(column); }
  bool IsNull(int column) const { return impl_->IsNull(column); }
  std::string Text(int column) const { return impl_->Text(column); }

 private:
  // Keeps the first failed bind in status(), so that Step and Run fail on it.
  void Check(const Status& s);

  std::unique_ptr<backend::StatementImpl> impl_;
  Status status_;
};

class Database {
 public:
  // A path opens (creating if needed) a SQLite file with WAL journaling,
  // synchronous=FULL and foreign keys on. postgresql://user@host:port/dbname (or
  // postgres://) connects to PostgreSQL. UNAVAILABLE when it cannot.
  static Result<Database> Open(const std::string& where);
  static bool IsPostgresUrl(const std::string& where);

  Dialect dialect() const { return impl_->dialect(); }
  Status Exec(const std::string& sql) { return impl_->Exec(sql); }
  Result<Statement> Prepare(const std::string& sql);
  int64_t Changes() const { return impl_->Changes(); }
  Result<int> SchemaVersion() { return impl_->SchemaVersion(); }
  Status SetSchemaVersion(int version) { return impl_->SetSchemaVersion(version); }
  // PostgreSQL: appends `rows` (CopyRows' binary data) to `table` (`columns`,
  // comma-separated) in one COPY. SQLite: UNIMPLEMENTED (its prepared inserts are as
  // fast).
  Status CopyIn(const std::string& table, const std::string& columns,
                const std::string& rows);
  // The last error of this connection as an INTERNAL status, prefixed with `what`.
  Status Error(const std::string& what) const;

 private:
  friend class Transaction;
  explicit Database(std::unique_ptr<backend::ConnectionImpl> impl)
      : impl_(std::move(impl)) {}
  std::unique_ptr<backend::ConnectionImpl> impl_;
};

// A write transaction: begun on construction, rolled back on destruction unless Commit()
// succeeded. kDeferred commits need not be on disk when Commit returns; the next
// durable commit takes them along.
class Transaction {
 public:
  enum class Durability { kDurable, kDeferred };
  explicit Transaction(Database& db, Durability durability = Durability::kDurable);
  ~Transaction();
  const Status& status() const { return status_; }
  Status Commit();

 private:
  Database& db_;
  Status status_;
  bool open_ = false;
};

}  // namespace luxpose::storage
