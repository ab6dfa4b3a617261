// PostgreSQL behind Database, through libpq: one connection, text parameters and
// results, SQLite's ? placeholders rewritten as $n.
#include <libpq-fe.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "storage/backend.h"

namespace luxpose::storage::backend {
namespace {

// SQLite's placeholders in PostgreSQL's form: ?N becomes $N, and a bare ? the next
// number after the largest so far (SQLite's rule). Quoted text is left alone. Sets
// `count` to the number of parameters.
std::string RewritePlaceholders(const std::string& sql, int& count) {
  std::string out;
  out.reserve(sql.size() + 16);
  count = 0;
  bool quoted = false;
  for (size_t i = 0; i < sql.size(); ++i) {
    char c = sql[i];
    if (c == '\'') quoted = !quoted;  // '' inside a literal toggles twice
    if (quoted || c != '?') {
      out += c;
      continue;
    }
    size_t j = i + 1;
    while (j < sql.size() && std::isdigit(static_cast<unsigned char>(sql[j]))) ++j;
    int n = j > i + 1 ? std::atoi(sql.substr(i + 1, j - i - 1).c_str()) : count + 1;
    count = std::max(count, n);
    out += "$" + std::to_string(n);
    i = j - 1;
  }
  return out;
}

Status PgError(const char* what, const PGconn* conn) {
  std::string message = PQerrorMessage(conn);
  while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
    message.pop_back();
  return Internal(std::string("postgres ") + what + ": " + message);
}

struct ResultDeleter {
  void operator()(PGresult* r) const { PQclear(r); }
};
using ResultPtr = std::unique_ptr<PGresult, ResultDeleter>;

// A statement runs when first stepped, and its whole result is then read row by row.
class PgStatement final : public StatementImpl {
 public:
  PgStatement(PGconn* conn, std::string sql, int params, int64_t* changes)
      : conn_(conn), sql_(std::move(sql)), params_(params), changes_(changes) {}

  Status BindInt(int index, int64_t value) override {
    return Set(index, std::to_string(value));
  }
  Status BindDouble(int index, double value) override {
    if (std::isnan(value)) return Set(index, std::nullopt);  // as SQLite: NaN is NULL
    if (std::isinf(value)) return Set(index, value > 0 ? "Infinity" : "-Infinity");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", value);
    return Set(index, std::string(buf));
  }
  Status BindText(int index, const std::string& value) override {
    return Set(index, value);
  }
  Status BindNull(int index) override { return Set(index, std::nullopt); }

  Result<bool> Step() override {
    if (!result_) {
      std::vector<const char*> values(params_.size());
      for (size_t i = 0; i < params_.size(); ++i)
        values[i] = params_[i] ? params_[i]->c_str() : nullptr;
      result_.reset(PQexecParams(conn_, sql_.c_str(), static_cast<int>(values.size()),
                                 nullptr, values.data(), nullptr, nullptr, 0));
      ExecStatusType st = result_ ? PQresultStatus(result_.get()) : PGRES_FATAL_ERROR;
      if (st != PGRES_TUPLES_OK && st != PGRES_COMMAND_OK) {
        Status s = PgError("query", conn_);
        result_.reset();
        return s;
      }
      const char* tuples = PQcmdTuples(result_.get());
      *changes_ = tuples && *tuples ? std::atoll(tuples) : 0;
      row_ = -1;
    }
    ++row_;
    return row_ < PQntuples(result_.get());
  }
  void Reset() override {
    result_.reset();
    for (auto& p : params_) p.reset();
  }
  int64_t Int(int column) const override {
    const char* v = Value(column);
    if (v[0] == 't' && v[1] == 0) return 1;  // booleans
    if (v[0] == 'f' && v[1] == 0) return 0;
    return std::atoll(v);
  }
  double Double(int column) const override { return std::strtod(Value(column), nullptr); }
  bool IsNull(int column) const override {
    return PQgetisnull(result_.get(), row_, column) != 0;
  }
  std::string Text(int column) const override { return Value(column); }

 private:
  Status Set(int index, std::optional<std::string> value) {
    if (index < 1 || index > static_cast<int>(params_.size())) {
      return Internal("postgres bind of parameter " + std::to_string(index) +
                      ": the statement has " + std::to_string(params_.size()));
    }
    params_[index - 1] = std::move(value);
    return Status::Ok();
  }
  const char* Value(int column) const { return PQgetvalue(result_.get(), row_, column); }

  PGconn* conn_;
  std::string sql_;
  std::vector<std::optional<std::string>> params_;
  int64_t* changes_;
  ResultPtr result_;
  int row_ = -1;
};

class PgConnection final : public ConnectionImpl {
 public:
  explicit PgConnection(PGconn* conn) : conn_(conn) {}
  ~PgConnection() override { PQfinish(conn_); }

  Dialect dialect() const override { return Dialect::kPostgres; }

  Status Exec(const std::string& sql) override {
    ResultPtr r(PQexec(conn_, sql.c_str()));
    ExecStatusType st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) return PgError("exec", conn_);
    const char* tuples = PQcmdTuples(r.get());
    changes_ = tuples && *tuples ? std::atoll(tuples) : 0;
    return Status::Ok();
  }

  Result<std::unique_ptr<StatementImpl>> Prepare(const std::string& sql) override {
    int params = 0;
    std::string rewritten = RewritePlaceholders(sql, params);
    return std::unique_ptr<StatementImpl>(
        new PgStatement(conn_, std::move(rewritten), params, &changes_));
  }

  int64_t Changes() const override { return changes_; }

  // READ COMMITTED; the Store locks the camera row it writes under (FOR UPDATE), which
  // serializes writers of one camera across replicas.
  Status Begin(bool durable) override {
    LUXPOSE_RETURN_IF_ERROR(Exec("BEGIN"));
    if (!durable) return Exec("SET LOCAL synchronous_commit = off");
    return Status::Ok();
  }
  Status Commit() override { return Exec("COMMIT"); }
  Status Rollback() override { return Exec("ROLLBACK"); }

  // Replicas starting together migrate one at a time: the first takes a transaction
  // advisory lock here (Migrate reads the version inside its transaction), the others
  // wait for it and then find the schema up to date.
  Result<int> SchemaVersion() override {
    LUXPOSE_RETURN_IF_ERROR(Exec("SELECT pg_advisory_xact_lock(7406357)"));
    ResultPtr exists(PQexec(conn_, "SELECT to_regclass('luxpose_schema') IS NOT NULL"));
    if (!exists || PQresultStatus(exists.get()) != PGRES_TUPLES_OK)
      return PgError("schema version", conn_);
    if (std::string(PQgetvalue(exists.get(), 0, 0)) != "t") return 0;
    ResultPtr r(PQexec(conn_, "SELECT version FROM luxpose_schema"));
    if (!r || PQresultStatus(r.get()) != PGRES_TUPLES_OK)
      return PgError("schema version", conn_);
    return PQntuples(r.get()) == 0 ? 0 : std::atoi(PQgetvalue(r.get(), 0, 0));
  }
  Status SetSchemaVersion(int version) override {
    return Exec(
        "CREATE TABLE IF NOT EXISTS luxpose_schema (version BIGINT NOT NULL); "
        "DELETE FROM luxpose_schema; INSERT INTO luxpose_schema VALUES (" +
        std::to_string(version) + ")");
  }
  std::string LastError() const override { return PQerrorMessage(conn_); }

  Status CopyIn(const std::string& copy_sql, const std::string& rows) override {
    ResultPtr start(PQexec(conn_, copy_sql.c_str()));
    if (!start || PQresultStatus(start.get()) != PGRES_COPY_IN)
      return PgError("copy", conn_);
    // In pieces of at most 1 MiB: PQputCopyData takes an int length.
    constexpr size_t kPiece = 1 << 20;
    bool sent = true;
    for (size_t at = 0; at < rows.size() && sent; at += kPiece) {
      const size_t n = std::min(kPiece, rows.size() - at);
      sent = PQputCopyData(conn_, rows.data() + at, static_cast<int>(n)) == 1;
    }
    const bool ended = PQputCopyEnd(conn_, sent ? nullptr : "client failed to send") == 1;
    Status status = Status::Ok();
    while (PGresult* r = PQgetResult(conn_)) {
      ResultPtr owned(r);
      if (PQresultStatus(r) != PGRES_COMMAND_OK && status.ok())
        status = PgError("copy", conn_);
      else if (status.ok())
        changes_ = std::atoll(PQcmdTuples(r));
    }
    if (status.ok() && !(sent && ended)) return PgError("copy data", conn_);
    return status;
  }

 private:
  PGconn* conn_;
  int64_t changes_ = 0;
};

void IgnoreNotice(void*, const char*) {}

}  // namespace

Result<std::unique_ptr<ConnectionImpl>> OpenPostgres(const std::string& url) {
  PGconn* conn = PQconnectdb(url.c_str());
  auto owned = std::make_unique<PgConnection>(conn);
  if (conn == nullptr || PQstatus(conn) != CONNECTION_OK) {
    std::string message = conn ? PQerrorMessage(conn) : "out of memory";
    while (!message.empty() && message.back() == '\n') message.pop_back();
    // The URL may hold a password: it is not repeated here.
    return Status(Code::kUnavailable, "cannot connect to PostgreSQL: " + message);
  }
  PQsetNoticeProcessor(conn, IgnoreNotice, nullptr);
  return std::unique_ptr<ConnectionImpl>(std::move(owned));
}

}  // namespace luxpose::storage::backend
