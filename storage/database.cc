#include "storage/database.h"

namespace luxpose::storage {

void Statement::Check(const Status& s) {
  if (!s.ok() && status_.ok()) status_ = s;
}

Statement& Statement::Bind(int index, int64_t value) {
  Check(impl_->BindInt(index, value));
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  Check(impl_->BindDouble(index, value));
  return *this;
}

Statement& Statement::Bind(int index, const std::string& value) {
  Check(impl_->BindText(index, value));
  return *this;
}

Statement& Statement::BindNull(int index) {
  Check(impl_->BindNull(index));
  return *this;
}

Statement& Statement::Bind(int index, std::optional<int64_t> value) {
  return value ? Bind(index, *value) : BindNull(index);
}

Statement& Statement::Bind(int index, std::optional<double> value) {
  return value ? Bind(index, *value) : BindNull(index);
}

bool Statement::Step() {
  if (!status_.ok()) return false;
  auto row = impl_->Step();
  if (!row.ok()) {
    status_ = row.status();
    return false;
  }
  return *row;
}

Status Statement::Run() {
  while (Step()) {
  }
  return status_;
}

void Statement::Reset() {
  status_ = Status::Ok();
  impl_->Reset();
}

bool Database::IsPostgresUrl(const std::string& where) {
  return where.rfind("postgresql://", 0) == 0 || where.rfind("postgres://", 0) == 0;
}

Result<Database> Database::Open(const std::string& where) {
  LUXPOSE_ASSIGN_OR_RETURN(auto impl, IsPostgresUrl(where) ? backend::OpenPostgres(where)
                                                           : backend::OpenSqlite(where));
  return Database(std::move(impl));
}

Result<Statement> Database::Prepare(const std::string& sql) {
  LUXPOSE_ASSIGN_OR_RETURN(auto impl, impl_->Prepare(sql));
  return Statement(std::move(impl));
}

Status Database::CopyIn(const std::string& table, const std::string& columns,
                        const std::string& rows) {
  return impl_->CopyIn("COPY " + table + " (" + columns + ") FROM STDIN (FORMAT binary)",
                       rows);
}

Status Database::Error(const std::string& what) const {
  return Internal(std::string(dialect() == Dialect::kSqlite ? "sqlite " : "postgres ") +
                  what + ": " + impl_->LastError());
}

Transaction::Transaction(Database& db, Durability durability) : db_(db) {
  status_ = db_.impl_->Begin(durability == Durability::kDurable);
  open_ = status_.ok();
}

Transaction::~Transaction() {
  if (open_) (void)db_.impl_->Rollback();
}

Status Transaction::Commit() {
  LUXPOSE_RETURN_IF_ERROR(status_);
  Status st = db_.impl_->Commit();
  if (st.ok()) open_ = false;
  return st;
}

}  // namespace luxpose::storage
