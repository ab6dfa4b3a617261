// The two SQL engines behind Database: what each must do, and how to open one. Only
// storage/database.cc uses this header; the Store sees Database alone.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/status.h"

namespace luxpose::storage {

enum class Dialect { kSqlite, kPostgres };

namespace backend {

// A prepared statement. Parameters and columns are as in SQLite: parameters 1-based,
// columns 0-based.
class StatementImpl {
 public:
  virtual ~StatementImpl() = default;
  virtual Status BindInt(int index, int64_t value) = 0;
  virtual Status BindDouble(int index, double value) = 0;
  virtual Status BindText(int index, const std::string& value) = 0;
  virtual Status BindNull(int index) = 0;
  // true with a row, false when done.
  virtual Result<bool> Step() = 0;
  // Rewinds and clears the bindings.
  virtual void Reset() = 0;
  virtual int64_t Int(int column) const = 0;
  virtual double Double(int column) const = 0;
  virtual bool IsNull(int column) const = 0;
  virtual std::string Text(int column) const = 0;
};

class ConnectionImpl {
 public:
  virtual ~ConnectionImpl() = default;
  virtual Dialect dialect() const = 0;
  virtual Status Exec(const std::string& sql) = 0;
  // `sql` uses SQLite's placeholders (? and ?N); a backend rewrites them as it needs.
  virtual Result<std::unique_ptr<StatementImpl>> Prepare(const std::string& sql) = 0;
  // Rows changed by the last statement run.
  virtual int64_t Changes() const = 0;
  // A write transaction, serialized against other writers of the same rows. Not
  // `durable`: its commit need not reach the disk before returning (a later durable
  // commit takes it along).
  virtual Status Begin(bool durable) = 0;
  virtual Status Commit() = 0;
  virtual Status Rollback() = 0;
  // The number of schema migrations applied.
  virtual Result<int> SchemaVersion() = 0;
  // Inside the migration's transaction.
  virtual Status SetSchemaVersion(int version) = 0;
  virtual std::string LastError() const = 0;
  // Runs `copy_sql` (COPY table (columns) FROM STDIN ...) with `rows` as its data:
  // PostgreSQL only; SQLite answers UNIMPLEMENTED.
  virtual Status CopyIn(const std::string& copy_sql, const std::string& rows) = 0;
};

Result<std::unique_ptr<ConnectionImpl>> OpenSqlite(const std::string& path);
Result<std::unique_ptr<ConnectionImpl>> OpenPostgres(const std::string& url);

}  // namespace backend
}  // namespace luxpose::storage
